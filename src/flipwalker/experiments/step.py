"""Flip-walking up a step from the floor with the plain 4-step cycle, and the search for the highest.

The robot's front starts `approach` m short of the step's face (the operator's choice in the paper's
trials: the gait has no approach logic of its own).
"""

from __future__ import annotations

from dataclasses import dataclass

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Record, Run, counted, highest

APPROACHES = (0.0, 0.04, 0.08, 0.12)  # m between the robot's front and the step's face, searched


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


def run_step(design: Design = MODEL_L, height: float = 0.05, approach: float = 0.08, seed: int = 0,
             max_flips: int = 12, ground: str = "floor", obstacle=None) -> StepResult:
    """Flip-walk forward at a step `height` m high whose face is `approach` m ahead of the robot, until
    both segments lie on its top (climbed) or a flip fails or `max_flips` flips have been made.
    `obstacle(height, face, ground=...)` builds another flat-topped obstacle than a terrain.Step (a
    terrain.SlottedFrame)."""
    from flipwalker.sim.model import geometry
    from flipwalker.sim.terrain import Step

    shape = Step if obstacle is None else obstacle
    run = Run(design, terrain=shape(height, design.segment_length / 2 + approach, ground=ground), seed=seed)
    twin, t0 = run.twin, run.twin.now()
    above = height + 0.5 * geometry(design).end_radius  # a segment lying on the top has its centre t/2 up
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
    """The highest step the robot flip-walks onto, from the best of `approaches` (m short of the face):
    for each, steps from `scan` m up `scan` apart until one fails, then bisection to `resolution` m.

    Returns {"height_m", "approach_m", "failed_height_m", "failure" of the best approach (None where no
    step was climbed), "by_approach": {approach: its height or None}, "runs": [StepResult.as_dict()]}.
    """
    from flipwalker.sim.terrain import Step

    attempt, runs = counted(lambda h, approach: run_step(design, h, approach, seed, ground=ground), progress)
    found = {}
    for approach in approaches:  # heights from `scan` up: a step must have a height
        found[approach] = highest(lambda x: attempt(scan + x, approach), scan, resolution, Step.MAX_HEIGHT - scan)
    climbed = {a: best[1].height_m for a, (best, _) in found.items() if best is not None}
    top = max(climbed, key=climbed.get) if climbed else None
    worst = found[top][1] if top is not None else None
    return {"model": design.name, "segment_length_m": design.segment_length,
            "height_m": climbed.get(top), "approach_m": top,
            "failed_height_m": worst[1].height_m if worst else None,
            "failure": worst[1].outcome if worst else None,
            "by_approach": {a: climbed.get(a) for a in approaches},
            "runs": [r.as_dict() for r in runs]}
