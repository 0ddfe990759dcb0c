"""Crossing a gap (paper Fig. 5) by the `cross_gap` maneuver, and driving alone for comparison.

The paper's operator drove the robot to the edge by its camera; so does this experiment: it places the
robot `placement` m short of the near edge (PLACEMENT by default). The twin's robot cannot sense an edge
ahead but by its camera (experiments/gap_edge.py, docs/gap-edge.md): its wheels sit just ahead of segment a's centre of mass, and when they roll over an edge the pitch
(-7 degrees) and the cell current (-30 %) say so only once they hang in the air, from where they cannot
back out (docs/paper-errata.md). From there the maneuver senses everything itself (gait/maneuvers.py):
it flips a bridge, backs up until the bridge's legs find the near side, flips onto the far segment and
ahead, and walks on, finding ground for every push. Touching the gap's bottom is a failure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import Record, Run, counted
from flipwalker.gait.settings import DEFAULTS

PLACEMENT = DEFAULTS["gap_placement"]  # m between the robot's front and the near edge, where cross_gap bridges:
# the middle of the placements that cross 180 mm (5 to 30 mm, `placements`)
MANEUVER_TIMEOUT_S = 90.0  # body time the maneuver may take
COMMANDS = {"flip to a bridge": 4}  # the commands an operator gives for a phase of cross_gap (a flip each);
# every other phase is one (a drive, the reposition, one flip)


@dataclass
class GapResult(Record):
    """One try at a gap. Widths and positions m, times s; phases: [name, start s, end s, outcome]."""

    model: str
    segment_length_m: float
    width_m: float
    depth_m: float
    placement_m: float  # where the operator put the robot's front: this far short of the near edge
    mode: str  # "flip" (the cross_gap maneuver) or "drive" (the wheels alone)
    crossed: bool  # both segments came to rest on the far platform
    flips_ok: int
    flips_failed: int
    outcome: str
    sim_seconds: float
    phases: list = field(default_factory=list)

    def operated(self, pause_s: float | None = None) -> list:
        """The phases as the paper's teleoperated run would time them (experiments.operator.operated: an
        operator's wait before each command; None: Fig. 5's PAUSE_S)."""
        from flipwalker.experiments.operator import PAUSE_S, operated

        return operated(self.phases, lambda name: COMMANDS.get(name, 1), PAUSE_S if pause_s is None else pause_s)


def across(run: Run, gap) -> bool:
    """Both segments lie on the far platform: their near ends beyond the gap, on its top."""
    half = run.design.segment_length / 2
    centres = [run.twin.segment_pose(s)[0] for s in "ab"]
    return all(c[0] - half > gap.edge + gap.width - 0.01 and c[2] > 0.0 for c in centres)


def bottom_watch(twin, frame_hook=None) -> tuple:
    """(touched, watch): watch(twin), called every tick, puts into the list `touched` the body time the gap's
    bottom (the floor under the platforms) first touches the robot; frame_hook still sees every tick."""
    touched, bottom = [], twin.model.geom("floor").id

    def watch(twin):
        if not touched and any(bottom in (c.geom1, c.geom2) for c in twin.data.contact[:twin.data.ncon]):
            touched.append(twin.now())
        if frame_hook is not None:
            frame_hook(twin)

    return touched, watch


def judged(outcome: str, crossed: bool, touched: list, t0: float) -> str:
    """A try's outcome as a gap judges it: touching the bottom fails it (at its body time since t0), and a
    maneuver that ended done short of the far platform did not cross."""
    if touched:
        return "failed: touched the bottom of the gap at %.1f s" % (touched[0] - t0)
    if not crossed and outcome == protocol.DONE:
        return "failed: ended short of the far platform"
    return outcome


def run_gap(design: Design = MODEL_L, width: float | None = None, seed: int = 0, mode: str = "flip",
            placement: float = PLACEMENT, depth: float | None = None, frame_hook=None,
            approach: float = 0.0) -> GapResult:
    """Cross a gap `width` m wide (the paper's 180 mm by default) and `depth` m deep (Gap's by default) from
    `placement` m short of its near edge, or from `approach` m short, told to the maneuver as the operator's
    reading of the distance (it drives up to PLACEMENT short itself), by the maneuver (mode "flip") or by
    driving straight at full duty (mode "drive"). Touching the gap's bottom is a failure: the robot did not cross over it. `frame_hook(twin)`
    sees every gait tick (harness.Run)."""
    from flipwalker.sim.terrain import Gap

    gap = Gap(Gap.width if width is None else width, edge=design.segment_length / 2 + (approach or placement),
              depth=Gap.depth if depth is None else depth)
    run = Run(design, terrain=gap, seed=seed, frame_hook=frame_hook)
    twin, t0 = run.twin, run.twin.now()
    touched, run.hook = bottom_watch(twin, frame_hook)
    if mode == "drive":
        outcome = run.command({"cmd": "drive", "left": 1.0, "right": 1.0, "duration": 2.0}, 3.0)
        phases = [["drive across", 0.0, round(twin.now() - t0, 2), outcome]]
        run.settle()  # where it comes to rest
    else:
        outcome = run.command({"cmd": "cross_gap", "approach": approach}, MANEUVER_TIMEOUT_S)
        phases = run.sequencer.timeline.phases
    crossed = across(run, gap) and not touched
    outcome, seq = judged(outcome, crossed, touched, t0), run.sequencer
    return GapResult(design.name, design.segment_length, gap.width, gap.depth, approach or placement, mode, crossed,
                     seq.flips_ok, seq.flips_failed, outcome, twin.now() - t0, phases)


WIDTHS = (0.10, 0.12, 0.14, 0.16, 0.18, 0.20, 0.22)  # m, the scan of `gap_widths`
PLACEMENTS = (0.0, 0.005, 0.01, 0.02, 0.03, 0.035, 0.04)  # m short of the edge, the scan of `placements`


def gap_widths(design: Design = MODEL_L, widths=WIDTHS, seed: int = 0, progress=None) -> dict:
    """The maneuver at each width from PLACEMENT. {"crossed": [m...], "widest_m", "runs": [GapResult]}."""
    attempt, runs = counted(lambda w: run_gap(design, w, seed), progress)
    crossed = [w for w in widths if attempt(w).crossed]
    return {"model": design.name, "segment_length_m": design.segment_length, "crossed": crossed,
            "widest_m": max(crossed) if crossed else None, "runs": [r.as_dict() for r in runs]}


def placements(design: Design = MODEL_L, width: float | None = None, spots=PLACEMENTS, seed: int = 0,
               progress=None) -> dict:
    """The maneuver at one width from each placement short of the edge: how exactly the operator must
    place the robot. {"crossed": [m...], "runs": [GapResult]}."""
    attempt, runs = counted(lambda p: run_gap(design, width, seed, placement=p), progress)
    return {"model": design.name, "crossed": [p for p in spots if attempt(p).crossed],
            "runs": [r.as_dict() for r in runs]}
