"""Up a step from the floor: the plain 4-step cycle from a placed start, or the `climb_step` maneuver from
any distance, and the search for the highest.

The plain cycle starts with the robot's front `approach` m short of the step's face (the operator's choice
in the paper's trials). The maneuver (gait/maneuvers.py) finds the face itself - it drives until the wheels
stall against it - backs off to its start distance and climbs; `highest_step_from_anywhere` claims a height
only where it climbs from enough seeded random approaches (harness.holds: 4 of 5).
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import SEEDS, STEP, STEP_TIMEOUT_S, Record, Run, counted, highest, over_seeds

APPROACHES = (0.0, 0.04, 0.08, 0.12)  # m between the robot's front and the step's face, searched
APPROACH = APPROACHES[2]  # m: one run's default start, one of those searched
FARTHEST = 0.6  # m: a random approach lies up to this far from the face (more than two segments)
SEARCH_M = 1.0  # m the maneuver may drive looking for the face: past FARTHEST, with room for its slow start
MANEUVER_TIMEOUT_S = 60.0  # body time the maneuver may take
LOWEST = 0.01  # m, the lowest step searched: a lower one the wheels drive over (the maneuver then reports
# that it found no face)
TOP = 1.2  # m of the step's top: room for the robot (0.5 m) wherever its quarter-metre flips land it. On a
# 0.6 m top a 20 mm step, which costs the flips little advance, carried the robot over the far edge


def random_approach(seed: int) -> float:
    """The seeded random distance, m, between the robot's front and the face, 0 to FARTHEST (a stream of its
    own, apart from the sensor noise's; seeds 0-4 give 100, 579, 463, 8 and 356 mm)."""
    return random.Random("approach %d" % seed).uniform(0.0, FARTHEST)


@dataclass
class StepResult(Record):
    """One walk up a step. Heights and distances m, time s."""

    model: str
    segment_length_m: float
    height_m: float
    approach_m: float
    climbed: bool  # both segments came to rest on the step's top
    flips_ok: int
    flips_failed: int
    outcome: str
    sim_seconds: float
    how: str = "cycle"  # "cycle" (placed, the plain cycle) or "climb_step" (the maneuver)
    phases: list = field(default_factory=list)  # the maneuver's: [name, start s, end s, outcome]


def on_top_above(design: Design, height: float) -> float:
    """The height, m, above which a segment's centre lies on the top of an obstacle `height` m high. One on
    the floor has its centre rho (the end radius) up, one across the edge about rho + h/2 and one on the top
    rho + h: three quarters of the way up tells the top apart, however low the step."""
    from flipwalker.sim.model import geometry

    return geometry(design).end_radius + 0.75 * height


def run_step(design: Design = MODEL_L, height: float = 0.05, approach: float = APPROACH, seed: int = 0,
             max_flips: int = 12, ground: str = "floor", maneuver: bool = False, obstacle=None,
             frame_hook=None) -> StepResult:
    """At a step `height` m high whose face is `approach` m ahead of the robot: the `climb_step` maneuver
    (`maneuver`), or the plain cycle flip after flip until both segments lie on its top (climbed), a flip
    fails or `max_flips` flips have been made. Climbed is judged from the twin's state either way.
    `obstacle(height, face, ground=...)` builds another flat-topped obstacle than a terrain.Step (a
    terrain.SlottedFrame). `frame_hook(twin)` sees every gait tick (harness.Run)."""
    from flipwalker.sim.terrain import Step

    face = design.segment_length / 2 + approach
    terrain = Step(height, face, TOP, ground=ground) if obstacle is None else obstacle(height, face, ground=ground)
    run = Run(design, terrain=terrain, seed=seed, frame_hook=frame_hook)
    twin, t0 = run.twin, run.twin.now()
    above = on_top_above(design, height)
    if maneuver:
        outcome = run.command({"cmd": "climb_step", "max_distance": SEARCH_M}, MANEUVER_TIMEOUT_S)
        on_top = all(twin.segment_pose(s)[0][2] > above for s in "ab")
        if outcome == protocol.DONE and not on_top:
            outcome = "failed: the maneuver ended, but not on the step's top"
        seq = run.sequencer
        climbed = on_top and outcome == protocol.DONE  # (on top of a failed flip is not a climb)
        return StepResult(design.name, design.segment_length, height, approach, climbed, seq.flips_ok,
                          seq.flips_failed, outcome, twin.now() - t0, "climb_step", seq.timeline.phases)
    outcome, on_top = protocol.DONE, False
    for _ in range(max_flips):
        outcome = run.command(STEP, timeout=STEP_TIMEOUT_S)
        if outcome != protocol.DONE:
            break
        lying = run.sequencer.estimator.pose == "flat"
        on_top = lying and all(twin.segment_pose(s)[0][2] > above for s in "ab")
        if on_top:
            break
    if outcome == protocol.DONE and not on_top:
        outcome = "failed: not on the step after %d flips" % max_flips
    seq = run.sequencer
    return StepResult(design.name, design.segment_length, height, approach, on_top, seq.flips_ok,
                      seq.flips_failed, outcome, twin.now() - t0)


def highest_step(design: Design = MODEL_L, seed: int = 0, approaches=APPROACHES, scan: float = 0.01,
                 resolution: float = 0.001, progress=None, ground: str = "floor") -> dict:
    """The highest step the robot flip-walks onto, from the best of `approaches` (m short of the face): for
    each, harness.highest over heights from `scan` m up, `scan` apart, bisected to `resolution` m.

    Returns {"height_m", "approach_m", "failed_height_m", "failure", "lower_failures" (the heights, m, it
    failed below height_m) of the best approach (None, [] where no step was climbed), "by_approach":
    {approach: its height or None}, "scan": [{"approach_m", "height_m",
    "climbed"}] of every height tried, lowest first, "runs": [StepResult.as_dict()]}.
    """
    from flipwalker.sim.terrain import Step

    attempt, runs = counted(lambda h, approach: run_step(design, h, approach, seed, ground=ground), progress)
    found = {a: highest(lambda h: attempt(h, a), scan, Step.MAX_HEIGHT, scan, resolution) for a in approaches}
    climbed = {a: s.best[1].height_m for a, s in found.items() if s.best is not None}
    top = max(climbed, key=climbed.get) if climbed else None
    worst = found[top].failed if top is not None else None
    return {"model": design.name, "segment_length_m": design.segment_length,
            "height_m": climbed.get(top), "approach_m": top,
            "lower_failures": found[top].below() if top is not None else [],
            "failed_height_m": worst[1].height_m if worst else None,
            "failure": worst[1].outcome if worst else None,
            "by_approach": {a: climbed.get(a) for a in approaches},
            "scan": sorted(({"approach_m": r.approach_m, "height_m": r.height_m, "climbed": r.climbed}
                            for r in runs), key=lambda row: (row["approach_m"], row["height_m"])),
            "runs": [r.as_dict() for r in runs]}


@dataclass
class StepTries(Record):
    """The maneuver at one height from seeded random approaches (m); climbed: enough of them (holds)."""

    model: str
    segment_length_m: float
    height_m: float
    climbed: bool
    successes: int
    seeds: list
    approaches_m: list
    runs: list  # StepResult.as_dict() of each


def step_from_anywhere(design: Design = MODEL_L, height: float = 0.05, seeds=range(SEEDS),
                       ground: str = "floor", progress=None, frame_hook=None) -> StepTries:
    """`climb_step` at a step `height` m high from random_approach(seed) for each seed (`frame_hook`: run_step's)."""
    attempt, _ = counted(lambda seed: run_step(design, height, random_approach(seed), seed, ground=ground,
                                               maneuver=True, frame_hook=frame_hook), progress)
    t = over_seeds(attempt, seeds, "climbed")
    return StepTries(design.name, design.segment_length, height, t["climbed"], t["successes"], t["seeds"],
                     [r["approach_m"] for r in t["tries"]], t["tries"])


def highest_step_from_anywhere(design: Design = MODEL_L, seeds=range(SEEDS), scan: float = 0.01,
                               resolution: float = 0.001, ground: str = "floor", progress=None) -> dict:
    """The highest step `climb_step` climbs from enough of the seeds' random approaches (holds):
    harness.highest over heights from LOWEST m up, `scan` apart, bisected to `resolution` m.

    Returns {"height_m", "failed_height_m", "successes" at each (of len(seeds)), "scan": [{"height_m",
    "climbed", "successes"}] of every height tried, lowest first, "lower_failures": the heights, m, below
    height_m that did not hold (a window the search stepped over), "tries": [StepTries]}."""
    from flipwalker.sim.terrain import Step

    done = [0]

    def tick(_, __):
        done[0] += 1
        if progress is not None:
            progress(done[0], None)

    found = highest(lambda h: step_from_anywhere(design, h, seeds, ground, tick), LOWEST, Step.MAX_HEIGHT, scan,
                    resolution)
    best, worst = found.best, found.failed
    tries = [t for _, t in sorted(found.tried, key=lambda xt: xt[0])]
    return {"model": design.name, "segment_length_m": design.segment_length, "how": "climb_step",
            "seeds": list(seeds),
            "height_m": best[1].height_m if best else None,
            "successes": best[1].successes if best else None,
            "failed_height_m": worst[1].height_m if worst else None,
            "failed_successes": worst[1].successes if worst else None,
            "scan": [{"height_m": t.height_m, "climbed": t.climbed, "successes": t.successes} for t in tries],
            "lower_failures": found.below(),
            "tries": [t.as_dict() for t in tries]}
