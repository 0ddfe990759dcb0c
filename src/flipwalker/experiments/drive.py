"""Driving on the wheels (Section IV-C's driving mode): straight, a distance, refreshed like the panel."""

from __future__ import annotations

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import Measured, Run, RunResult

REFRESH_S = 0.25  # s between drive commands: before the deadman, as the panel refreshes a held arrow


def run_drive(design: Design = MODEL_L, distance: float = 2.5, seed: int = 0, terrain: str = "floor",
              duty: float = 1.0, frame_hook=None, progress=None, timeout: float = 60.0, recorder=None) -> RunResult:
    """Drive straight at `duty` until the robot has covered `distance` m; progress(metres, distance). The
    drive is one held command (refreshed as the panel's held button is), so no operator waits in it."""
    run = Run(design, terrain, seed, frame_hook, recorder=recorder, operator=0.0)
    twin = run.twin
    start = Measured(run)
    outcome = protocol.DONE
    drive = {"cmd": "drive", "left": duty, "right": duty, "duration": 2 * REFRESH_S}
    run.start(drive)
    refresh = twin.now()
    while twin.centroid()[0] - start.x0 < distance:
        if twin.now() - start.t0 > timeout:
            outcome = "failed: did not cover %.2f m in %.0f s" % (distance, timeout)
            break
        if twin.now() - refresh >= REFRESH_S:
            run.start(drive)
            refresh = twin.now()
        run.tick()
        if progress is not None:
            progress(min(distance, twin.centroid()[0] - start.x0), distance)
    run.sequencer.halt()
    return start.result("drive", 0, outcome)
