"""The legs' sweep (gait.sweep, setting leg_rate) over the kinematic body: commands move at the set rate,
a halt holds legs where they are, and the cycle still flips."""

import math

import pytest

from flipwalker import protocol
from flipwalker.gait.sequencer import Sequencer
from kinematic import KinematicBody
from test_sequencer import DT, flat_body, run

RATE = math.radians(90)


def leg_commands(body, segment):
    return [angle for kind, s, angle in (e for e in body.log if e[0] == "leg") if s == segment]


def test_a_swept_leg_command_moves_at_the_rate_and_ends_on_its_target():
    body = flat_body()
    seq = Sequencer(body, {"leg_rate": RATE})
    seq.start(protocol.parse_command({"cmd": "leg", "segment": "b", "angle": 90}))
    outcome, took = run(seq, body)
    assert outcome == protocol.DONE
    assert took == pytest.approx(1.0, abs=0.1)  # 90 deg at 90 deg/s (the servo itself turns at 400)
    sent = leg_commands(body, "b")
    assert sent[-1] == pytest.approx(math.radians(90))
    steps = [b - a for a, b in zip([0.0] + sent, sent)]
    assert len(sent) > 40 and max(steps) <= RATE * DT + 1e-9 and min(steps) >= 0


def test_without_a_rate_the_command_goes_straight_to_the_servo():
    body = flat_body()
    seq = Sequencer(body)
    seq.start(protocol.parse_command({"cmd": "leg", "segment": "b", "angle": 90}))
    outcome, took = run(seq, body)
    assert outcome == protocol.DONE and took < 0.35
    assert leg_commands(body, "b") == [pytest.approx(math.radians(90))]


def test_a_halt_mid_sweep_holds_the_legs_where_they_are():
    body = flat_body()
    seq = Sequencer(body, {"leg_rate": RATE})
    seq.start(protocol.parse_command({"cmd": "leg", "segment": "a", "angle": -120}))
    for _ in range(25):
        seq.tick()
        body.advance(DT)
    seq.halt()
    held = body.target["a"]
    assert -math.radians(60) < held < -math.radians(30)
    for _ in range(50):
        assert seq.tick() is None
        body.advance(DT)
    assert body.target["a"] == held and body.angle["a"] == pytest.approx(held)


def test_the_cycle_flips_with_swept_legs_and_takes_longer():
    took = {}
    for rate in (None, RATE):
        body = KinematicBody()
        seq = Sequencer(body, {"leg_rate": rate})
        took[rate] = 0.0
        for _ in range(4):  # a cycle: four steps
            seq.start(protocol.parse_command({"cmd": "step", "direction": "forward"}))
            outcome, t = run(seq, body)
            assert outcome == protocol.DONE
            took[rate] += t
        assert seq.flips_ok == 4 and seq.flips_failed == 0 and body.flips.flips == 4
    assert took[RATE] > took[None] + 2.0


def test_a_maneuvers_drive_after_a_swept_flip_starts_once_the_legs_are_home_and_the_operators_at_once():
    """The wheels' watches read the cell current (gait.wheels): a servo sweeping home must not be in it, nor
    a leg swinging home scrape the ground. An operator's drive command turns the wheels as it arrives."""
    body = KinematicBody()
    seq = Sequencer(body, {"leg_rate": RATE})
    seq.start(protocol.parse_command({"cmd": "step", "direction": "forward"}))
    assert run(seq, body)[0] == protocol.DONE
    assert seq.legs.sweeping()  # the flip is done, its legs still on their way home
    drive = seq.drive(1.0, 1.0, 0.5, sensed=lambda: False)  # a maneuver's drive, watched
    while next(drive, protocol.DONE) is None:
        seq.tick()
        body.advance(DT)
    turning = next(i for i, e in enumerate(body.log) if e[0] == "wheels" and e[1] != 0.0)
    assert not any(e[0] == "leg" for e in body.log[turning:])  # no leg moved while the wheels turned
    seq.start(protocol.parse_command({"cmd": "step", "direction": "forward"}))
    assert run(seq, body)[0] == protocol.DONE and seq.legs.sweeping()
    seq.start(protocol.parse_command({"cmd": "drive", "left": 0.5, "right": 0.5, "duration": 0.5}))
    assert body.log[-1] == ("wheels", 0.5, 0.5)  # the operator's: at once, the legs still on their way
    _, took = run(seq, body)
    assert took == pytest.approx(0.5, abs=0.05)  # for its duration, not the sweep's rest as well
