"""Maneuvers (gait/maneuvers.py): the stall watch on current traces, and climb_step through the real
controller and sequencer on the kinematic body (its timeline, its failure, and the deadman ending it after
its current part). The twin's climbs are in tests/sim/test_step_maneuver.py.

pytest-free and MicroPython-safe: tests/micropython runs this module inside MicroPython too.
"""

import math

from flipwalker import protocol
from flipwalker.gait.maneuvers import CLIMB_FLIPS
from flipwalker.gait.wheels import Face, Stall
from test_controller import DT, bare, make, run, status, ticks_until


def stall_at(trace, seconds):
    """The first body time at which Stall calls the current `trace(t)` (A) stalled, or None."""
    watch = Stall(0.0)
    for k in range(int(round(seconds / DT))):
        t = k * DT
        if watch.update(t, trace(t)):
            return t
    return None


def wobble(t):
    """Driving's ripple on the current: +-2 %, a 0.4 s period, as the twin shows at full duty."""
    return 1.0 + 0.02 * math.sin(2 * math.pi * t / 0.4)


def starting(t):
    """A drive from rest: the starting peak (3.2 A) falls to the running level (2.1 A) within 0.6 s."""
    return (2.1 + 1.1 * math.exp(-t / 0.15)) * wobble(t)


def test_a_stall_is_the_current_climbing_back_toward_its_starting_peak():
    hits_face = lambda t: starting(t) if t < 1.5 else 3.2  # noqa: E731
    t = stall_at(hits_face, 3.0)
    assert t is not None and 1.5 + Stall.HOLD_S - 1e-9 <= t <= 1.5 + Stall.HOLD_S + 0.1, t


def test_a_current_that_only_falls_and_ripples_is_never_a_stall():
    assert stall_at(starting, 5.0) is None


def test_wheels_that_never_got_going_are_stalled_once_the_start_has_passed():
    t = stall_at(lambda t: 3.2 * wobble(t), 2.0)  # it started against the face
    assert t is not None and t <= Stall.SETTLE_S + Stall.HOLD_S + DT + 1e-9, t


def face_at(trace, seconds):
    """(the first body time at which Face sees a face in the current `trace(t)` (A), or None, its `why`)."""
    watch = Face(0.0)
    for k in range(int(round(seconds / DT))):
        t = k * DT
        if watch.update(t, trace(t), 0.0):
            return t, watch.why
    return None, watch.why


def test_a_face_is_a_stall_or_wheels_that_rolled_and_stopped_carrying_the_robot():
    hits_face = lambda t: starting(t) if t < 1.5 else 3.2  # noqa: E731
    t, why = face_at(hits_face, 3.0)
    assert why == "stalled" and t <= 1.5 + Stall.HOLD_S + 0.1, (t, why)
    # a face lower than the wheels' radius: the nose rides onto its corner and the wheels spin free
    rides_up = lambda t: starting(t) if t < 1.5 else 1.1  # noqa: E731
    t, why = face_at(rides_up, 3.0)
    assert why == "spinning free" and 1.5 < t < 1.5 + 0.4, (t, why)
    assert face_at(starting, 5.0) == (None, None)  # open floor: rolling all the way
    # wheels that spin free from the start (snow) never rolled: no face, whatever the current does
    assert face_at(lambda t: 1.1 + 2.0 * math.exp(-t / 0.05), 3.0) == (None, None)


def test_climb_step_keeps_its_timeline_and_ends_once_its_flips_reckon_the_rear_past_the_face():
    # the kinematic body's current never falls (it never gets going: a face at once) and its segments
    # always land level: the maneuver finds the face, backs off, and flips until the cycle's reckoning
    # carries the rear past the face (a step too low to tilt a segment), then ends level
    controller, body = make()
    record = controller.submit({"cmd": "climb_step", "max_distance": 1.0})
    while status(controller, record) not in protocol.FINAL:  # read before the keepalives' records push it out
        assert body.t < 60.0, "still running after 60 s"
        run(controller, body, 0.2)
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.DONE, out
    g = controller.controller.sequencer.settings
    flips = math.ceil((g["step_start"] + g["cycle_advance"]) / (g["cycle_advance"] / 4) - 1e-9)
    flips += flips % 2  # and lying flat
    names = [p[0] for p in out["phases"]]
    assert names[:3] == ["find the face", "back off to the start", "climb: flip 1"], names
    assert len(names) == 2 + flips and body.flips.flips == flips < CLIMB_FLIPS, (names, flips)
    assert out["phases"][0][3] == "sensed" and out["phases"][1][3] == protocol.DONE
    assert all(p[1] <= p[2] for p in out["phases"]) and out["phases"][1][1] == out["phases"][0][2]


def test_a_climb_step_whose_client_is_gone_stops_driving_at_once():
    controller, body = bare()
    record = controller.submit({"cmd": "climb_step"})
    run(controller, body, protocol.DEADMAN_S + 2 * DT)  # the face is found at 0.5 s: it is backing off
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.CANCELLED and "deadman" in out["reason"], out
    assert out["reason"].endswith("; stopped"), out
    assert body.duty == (0.0, 0.0) and body.flips.flips == 0
    assert [p[0] for p in out["phases"]] == ["find the face", "back off to the start"], out["phases"]


def test_an_estop_mid_maneuver_records_the_phase_it_cut():
    controller, body = make()
    record = controller.submit({"cmd": "climb_step"})
    run(controller, body, 0.2)  # driving to the face: the first phase is in progress
    controller.submit({"cmd": "estop"})
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.CANCELLED, out
    assert len(out["phases"]) == 1, out["phases"]
    name, start, end, outcome = out["phases"][0]
    assert name == "find the face" and start <= end and outcome.startswith("cut short: "), out["phases"]


def test_a_climb_step_whose_client_is_gone_mid_flip_lands_that_flip_and_starts_no_other():
    controller, body = make()
    record = controller.submit({"cmd": "climb_step"})
    k = 0
    while body.flips.turning is None:  # signs of life until the first flip is in the air
        assert body.t < 10.0, "no flip began"
        run(controller, body, DT)
        k += 1
        if k % 10 == 0:
            controller.keepalive()
    ticks_until(controller.controller, body, lambda: status(controller, record) in protocol.FINAL, 10.0)
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.CANCELLED and "stopped before 'climb: flip 2'" in out["reason"], out
    assert body.flips.flips == 1 and body.flips.turning is None


def test_traction_reads_rolling_dragging_and_spinning_free_off_the_drives_own_peak():
    from flipwalker.gait.wheels import Traction

    def verdict(level, pitch=0.0, seconds=1.5):
        watch, last = Traction(0.0), None
        for k in range(int(round(seconds / DT))):
            t = k * DT
            last = watch.update(t, (level + (3.8 - level) * math.exp(-t / 0.15)) * wobble(t), pitch)
        return last

    assert verdict(2.25) == "rolling"  # the level floor: 0.59 of the 3.8 A peak
    assert verdict(3.05) == "dragging"  # grass: 0.8
    assert verdict(1.15) == "spinning free"  # high-centred on a stone, or sunk in snow: 0.3
    assert verdict(2.25, pitch=math.radians(14)) == "tilted"


def test_travel_flips_a_cycle_wherever_the_wheels_do_not_carry_it_and_tries_them_again():
    # the kinematic body's current never falls from its start: the wheels labour, so every drive says so
    controller, body = make()
    record = controller.submit({"cmd": "travel", "distance": 1.0})
    while status(controller, record) not in protocol.FINAL:
        assert body.t < 60.0, "still travelling after 60 s"
        run(controller, body, 0.2)
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.DONE, out
    names = [p[0] for p in out["phases"]]
    assert names == ["drive", "flip-walk a cycle (wheels dragging)"] * 3, names  # 0.49 m a cycle
    assert body.flips.flips == 12 and body.duty == (0.0, 0.0)
