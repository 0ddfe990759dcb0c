"""Flip-walking on the ground (Section IV): a number of 4-step cycles, or until a distance."""

from __future__ import annotations

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Measured, Run, RunResult


def run_flip(design: Design = MODEL_L, cycles: int = 4, seed: int = 0, terrain: str = "floor",
             distance: float | None = None, frame_hook=None, progress=None, gait: dict | None = None,
             recorder=None, operator: float | None = None) -> RunResult:
    """Flip-walk `cycles` full cycles (or until `distance` m); progress(done, total) after each flip. A flip
    is one command, so `operator` (s; None: experiments.harness.conditions()'s) waits between flips."""
    run = Run(design, terrain, seed, frame_hook, gait, recorder, operator=operator)
    start = Measured(run)
    outcome, flips, total = protocol.DONE, 0, 4 * cycles
    while (distance is None and flips < total) or (distance is not None and run.twin.centroid()[0] - start.x0 < distance):
        outcome = run.command(STEP, timeout=STEP_TIMEOUT_S)
        flips += 1
        if progress is not None:
            progress(flips, total if distance is None else None)
        if outcome != protocol.DONE:
            break
    return start.result("flip", flips / 4.0, outcome)
