"""Driving on the wheels, straight, a distance, refreshed like the panel: flat (Section IV-C's driving mode,
segment b dragged behind) or stacked (b carried upside down on the wheeled segment a: a mode the paper does
not have, issue 23, docs/stacked-driving.md)."""

from __future__ import annotations

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import STEP_TIMEOUT_S, Measured, Run, RunResult
from flipwalker.gait.estimator import UP

REFRESH_S = 0.25  # s between drive commands: before the deadman, as the panel refreshes a held arrow
STACK = {"cmd": "stack"}  # from the twin's start (flat, a leading) one flip: b onto a
OFF = "failed: segment b came off the stack"


def carried(twin) -> bool:
    """The twin's truth, which no sensor of the robot reads: a lies face up and b face down above it (each
    segment's normal within the estimator's UP share of the vertical), so b still rides on a."""
    (_, _, za), qa = twin.segment_pose("a")
    (_, _, zb), qb = twin.segment_pose("b")
    return _normal_z(qa) > UP and _normal_z(qb) < -UP and zb > za


def _normal_z(q) -> float:
    """The vertical component of a body's z axis, from its quaternion (w, x, y, z)."""
    _, x, y, _ = q
    return 1.0 - 2.0 * (x * x + y * y)


def run_drive(design: Design = MODEL_L, distance: float = 2.5, seed: int = 0, terrain: str = "floor",
              duty: float = 1.0, frame_hook=None, progress=None, timeout: float = 60.0, recorder=None,
              stacked: bool = False, watch=None) -> RunResult:
    """Drive straight at `duty` until the robot has covered `distance` m; progress(metres, distance). The
    drive is one held command (refreshed as the panel's held button is), so no operator waits in it.
    `stacked`: first the `stack` command, then the same drive with b riding on a; the result measures the
    drive alone (the flip onto the stack is not in its time, energy or distance), and the drive fails the
    moment b comes off (carried). `watch(run)`, each tick: an outcome it returns ends the drive."""
    run = Run(design, terrain, seed, frame_hook, recorder=recorder, operator=0.0)
    outcome = stack(run) if stacked else protocol.DONE
    start = Measured(run)

    def covered():
        metres = run.twin.centroid()[0] - start.x0
        if progress is not None:
            progress(min(distance, metres), distance)
        return metres >= distance

    def checked(run):
        return (OFF if stacked and not carried(run.twin) else None) or (watch(run) if watch else None)

    if outcome == protocol.DONE:
        late = "failed: did not cover %.2f m in %.0f s" % (distance, timeout)
        outcome = hold(run, duty, duty, covered, timeout, checked, late)
    return start.result("drive_stacked" if stacked else "drive", 0, outcome)


def drive_level(design: Design = MODEL_L, distance: float = 1.0, seed: int = 0, terrain: str = "floor") -> tuple:
    """A straight drive's running current over its starting peak, read by gait.wheels.Level from the cell as
    the robot's own watches read it, from the wheels' start, and its speed: (share or None, m/s, outcome). On
    a level floor they are the robot's drive_level and drive_speed settings, what the watches' shares scale
    with and what its dead reckoning carries a drive by."""
    from flipwalker.gait.wheels import Level

    level = []

    def read(run):
        body = run.sequencer.body
        level[:] = level or [Level(body.now())]
        level[0].update(body.now(), body.battery()[1])

    drive = run_drive(design, distance, seed, terrain, watch=read)
    return (level[0].share() if level else None), drive.speed_bl_per_s * design.segment_length, drive.outcome


def stack(run: Run) -> str:
    """The `stack` command on `run`, to rest with b carried on a: protocol.DONE or why not."""
    outcome = run.command(STACK, 3 * STEP_TIMEOUT_S)  # up to three flips
    if outcome == protocol.DONE and not (run.settle() and carried(run.twin)):
        outcome = "failed: the stack did not come to rest with b carried on a"
    return outcome


def hold(run: Run, left: float, right: float, until, timeout: float, watch=None, late=None) -> str:
    """Hold the wheel duties `left`, `right` (a drive command refreshed every REFRESH_S, as the panel's held
    arrow) until `until()` holds: protocol.DONE; or `timeout` s pass (`late`, or 'failed: timeout ...'); or
    watch(run), each tick, returns an outcome. The wheels stop after."""
    twin = run.twin
    drive = {"cmd": "drive", "left": left, "right": right, "duration": 2 * REFRESH_S}
    t0 = refresh = twin.now()
    run.start(drive)
    outcome = protocol.DONE
    while not until():
        if twin.now() - t0 > timeout:
            outcome = late or "failed: timeout after %.1f s" % timeout
            break
        if twin.now() - refresh >= REFRESH_S:
            run.start(drive)
            refresh = twin.now()
        run.tick()
        outcome = (watch(run) if watch else None) or protocol.DONE
        if outcome != protocol.DONE:
            break
    run.sequencer.halt()
    return outcome
