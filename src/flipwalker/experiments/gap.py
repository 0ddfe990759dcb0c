"""Crossing a gap (paper Fig. 5): the operator's sequence, scripted, and driving alone for comparison.

The paper's robot drives to the edge, flips to form a bridge, flips on, repositions so that its servo leg
can touch the original side, and flips up onto the far side. In the twin the same sequence reads (the
robot's front at the near edge, segment b trailing):

1. one flip-walking cycle: b ends as a bridge across the gap, a on the far side;
2. b's next push finds no floor under its legs and falls back, so the robot drives back until b's legs
   reach the near side (REPOSITION_BACK_S), and b flips onto a;
3. stacked, it drives on (REPOSITION_ON_S), so that a's legs will find the far side, and b flips ahead;
4. it drives on again (a, now trailing, must push off the far platform, not the gap) and flip-walks on.

The drive times are the script's fixed choices (an operator's), the same for every width: `gap_widths`
reports which widths that script crosses. Touching the gap's bottom is a failure. Measured (Model L,
0.3 m deep): 100 and 140 mm crossed; at the paper's 180 mm the bridge's own cycle leaves segment a propped
on its edge with b hanging into the gap, and nothing in the script gets it out (in a 0.1 m deep gap the
same script gets across only by leaning on the bottom). A sensed maneuver in the gait is not built yet.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Record, Run, counted

REPOSITION_BACK_S = 0.5  # s at full duty backward, once the bridge's push has fallen back
REPOSITION_ON_S = 0.3  # s at full duty forward, stacked and again once b lies ahead


@dataclass
class GapResult(Record):
    """One try at a gap. Widths and positions m, times s; phases: [name, start s, end s, outcome]."""

    model: str
    segment_length_m: float
    width_m: float
    depth_m: float
    mode: str  # "flip" (the scripted sequence) or "drive" (the wheels alone)
    crossed: bool  # both segments came to rest on the far platform
    flips_ok: int
    flips_failed: int
    outcome: str
    sim_seconds: float
    phases: list = field(default_factory=list)


def _across(run: Run, gap) -> bool:
    """Both segments lie on the far platform: their near ends beyond the gap, on its top."""
    half = run.design.segment_length / 2
    centres = [run.twin.segment_pose(s)[0] for s in "ab"]
    return all(c[0] - half > gap.edge + gap.width - 0.01 and c[2] > 0.0 for c in centres)


def run_gap(design: Design = MODEL_L, width: float | None = None, seed: int = 0, mode: str = "flip",
            max_flips: int = 10, depth: float | None = None) -> GapResult:
    """Cross a gap `width` m wide (the paper's 180 mm by default) and `depth` m deep (Gap's by default) from
    its near edge, by the scripted sequence (mode "flip") or by driving straight at full duty (mode
    "drive"). Touching the gap's bottom is a failure: the robot did not cross over it."""
    from flipwalker.sim.terrain import Gap

    gap = Gap(Gap.width if width is None else width, edge=design.segment_length / 2,  # at a's front end
              depth=Gap.depth if depth is None else depth)
    run = Run(design, terrain=gap, seed=seed)
    twin, t0, phases, touched = run.twin, run.twin.now(), [], []
    bottom = twin.model.geom("floor").id

    def watch(twin):
        if not touched and any(bottom in (c.geom1, c.geom2) for c in twin.data.contact[:twin.data.ncon]):
            touched.append(twin.now())

    run.hook = watch

    def phase(name, *commands):
        start, outcome = twin.now() - t0, protocol.DONE
        for obj in commands:
            outcome = run.command(obj, timeout=STEP_TIMEOUT_S)
            if outcome != protocol.DONE:
                break
        phases.append([name, round(start, 2), round(twin.now() - t0, 2), outcome])
        return outcome

    def drive(seconds, duty=1.0):
        return {"cmd": "drive", "left": duty, "right": duty, "duration": seconds}

    if mode == "drive":
        phase("drive across", drive(2.0))
        outcome = protocol.DONE if _across(run, gap) else "failed: the wheels did not carry the robot across"
    else:
        outcome = phase("flip to a bridge", *[STEP] * 4)
        if outcome == protocol.DONE and phase("push off the bridge", STEP) != protocol.DONE:
            phase("reposition: back until b's legs reach the near side", drive(REPOSITION_BACK_S, -1.0))
            outcome = phase("flip onto the other segment", STEP)
        if outcome == protocol.DONE:
            phase("reposition: on, stacked", drive(REPOSITION_ON_S))
            outcome = phase("flip ahead onto the far side", STEP)
        if outcome == protocol.DONE:
            phase("reposition: on", drive(REPOSITION_ON_S))
        flips = 0
        while outcome == protocol.DONE and not _across(run, gap) and flips < max_flips:
            flips += 1
            outcome = phase("flip-walk on", STEP)
        if outcome == protocol.DONE and not _across(run, gap):
            outcome = "failed: not across after %d more flips" % max_flips
    if touched:
        outcome = "failed: touched the bottom of the gap at %.1f s" % (touched[0] - t0)
    seq = run.sequencer
    return GapResult(design.name, design.segment_length, gap.width, gap.depth, mode, outcome == protocol.DONE,
                     seq.flips_ok, seq.flips_failed, outcome, twin.now() - t0, phases)


WIDTHS = (0.10, 0.14, 0.18, 0.22, 0.26)  # m, the scan of `gap_widths`


def gap_widths(design: Design = MODEL_L, widths=WIDTHS, seed: int = 0, progress=None) -> dict:
    """The scripted sequence at each width (no search for the widest: the script's drives suit some widths
    and not the narrower ones, so success is not monotonic). {"crossed": [m...], "runs": [GapResult]}."""
    attempt, runs = counted(lambda w: run_gap(design, w, seed), progress)
    crossed = [w for w in widths if attempt(w).crossed]
    return {"model": design.name, "segment_length_m": design.segment_length, "crossed": crossed,
            "runs": [r.as_dict() for r in runs]}
