"""The sequencer's state machine over the kinematic fake body (the full physics cycle is in tests/sim)."""

import math

import pytest

from flipwalker import protocol
from flipwalker.gait.sequencer import Sequencer
from kinematic import KinematicBody

DT = 0.02


def flat_body(blocked=None):
    """A body whose segments never turn (its IMUs read lying flat), legs slewing at 400 deg/s."""
    return KinematicBody(weak=True, blocked=blocked)


def run(seq, body, limit=30.0):
    """Tick until an outcome; returns (outcome, body time taken)."""
    t0 = body.t
    while body.t - t0 < limit:
        outcome = seq.tick()
        body.advance(DT)
        if outcome is not None:
            return outcome, body.t - t0
    raise AssertionError("no outcome within %.1f s; phase %s" % (limit, seq.phase))


def test_drive_runs_for_its_duration_then_stops_the_wheels():
    body = flat_body()
    seq = Sequencer(body)
    seq.start(protocol.parse_command({"cmd": "drive", "left": 0.5, "right": -0.25, "duration": 0.4}))
    assert seq.busy and body.duty == (0.5, -0.25)
    outcome, took = run(seq, body)
    assert outcome == protocol.DONE and took == pytest.approx(0.42, abs=0.03)
    assert body.duty == (0.0, 0.0) and not seq.busy and seq.phase == "idle"


def test_a_new_drive_replaces_the_running_one_and_turn_spins_left_for_positive_speed():
    body = flat_body()
    seq = Sequencer(body)
    seq.start(protocol.parse_command({"cmd": "drive", "left": 1, "right": 1, "duration": 0.2}))
    seq.tick()
    body.advance(DT)
    seq.start(protocol.parse_command({"cmd": "turn", "speed": 0.6, "duration": 0.3}))
    assert body.duty == (-0.6, 0.6)
    outcome, took = run(seq, body)
    assert outcome == protocol.DONE and took >= 0.28


def test_leg_command_reaches_its_angle_or_reports_a_stall():
    body = flat_body(blocked={"b": math.radians(40)})
    seq = Sequencer(body)
    seq.start(protocol.parse_command({"cmd": "leg", "segment": "a", "angle": -90}))
    assert run(seq, body)[0] == protocol.DONE
    assert body.angle["a"] == pytest.approx(math.radians(-90), abs=0.03)
    seq.start(protocol.parse_command({"cmd": "leg", "segment": "b", "angle": 120}))
    outcome, _ = run(seq, body)
    assert outcome.startswith("failed: leg b stalled at 40.0 deg (target 120.0 deg)")


def test_halt_stops_wheels_holds_legs_and_returns_no_outcome():
    body = flat_body()
    seq = Sequencer(body)
    seq.start(protocol.parse_command({"cmd": "leg", "segment": "a", "angle": 100}))
    for _ in range(5):
        seq.tick()
        body.advance(DT)
    body.duty = (0.3, 0.3)
    held = body.angle["a"]
    seq.halt()
    assert not seq.busy and body.duty == (0.0, 0.0) and body.target["a"] == held
    assert seq.tick() is None


def test_a_flip_that_never_happens_is_retried_then_failed_with_the_reason():
    body = flat_body()  # the IMUs never see a turn: the segment "falls back" every time
    seq = Sequencer(body)
    seq.start(protocol.parse_command({"cmd": "flip_forward", "steps": 4}))
    seq.tick()  # lying flat with a in front: the first tick starts step 1, the trailing b's push
    assert seq.phase == "flip 1/4, step 1/4: b pushes off the ground"
    assert body.target["b"] == seq.settings["push_angle"] and body.target["a"] == 0.0
    outcome, _ = run(seq, body)
    assert outcome == "failed: flip failed: segment b fell back after 2 tries"
    pushes = [e[2] for e in body.log if e[:2] == ("leg", "b") and e[2] > 2.0]
    assert len(pushes) == 2  # pushed twice, and legs folded after each try
    assert body.target["b"] == 0.0 and seq.flips_failed == 2 and seq.flips_ok == 0


def test_unknown_motion_is_refused():
    with pytest.raises(ValueError):
        Sequencer(flat_body()).start({"cmd": "stop"})


@pytest.mark.parametrize("retries, ends", [(1, protocol.DONE), (0, "failed: flip failed")])
def test_a_segment_propped_upright_on_a_stone_is_pushed_again(retries, ends):
    # rough ground: the flip stops with the segment upright on an edge, at rest; with a retry left the
    # sequencer pushes once more from there instead of waiting for it to settle back
    body = KinematicBody(props=1)
    seq = Sequencer(body, {"retries": retries})
    seq.start(protocol.parse_command({"cmd": "step", "direction": "forward"}))
    outcome, _ = run(seq, body)
    assert outcome.startswith(ends), outcome
    if ends == protocol.DONE:
        assert seq.config["pose"] == "stacked" and seq.config["top"] == "b"
        assert (seq.flips_ok, seq.flips_failed) == (1, 1) and body.flips.flips == 1
    else:
        assert "came to rest on its edge" in outcome and seq.flips_ok == 0


def test_a_flip_that_lands_as_it_should_just_before_the_timeout_is_done_not_failed():
    # legs reach the ground at ~0.25 s, the turn takes 0.5 s: it lands at ~0.77 s, too late to sit still
    # for the 0.25 s settle time before a 0.85 s timeout; on rocks such a slow landing was called a failure
    body = KinematicBody()
    seq = Sequencer(body, {"flip_timeout": 0.85})
    seq.start(protocol.parse_command({"cmd": "step", "direction": "forward"}))
    outcome, _ = run(seq, body)
    assert outcome == protocol.DONE and (seq.flips_ok, seq.flips_failed) == (1, 0)
    assert seq.config["pose"] == "stacked" and seq.config["top"] == "b"


def test_backward_from_flat_is_refused_and_tried_anyway_it_vaults_forward_so_the_check_fails_it():
    # the leading segment's push lifts its rear end, not its front: it turns over forward (the twin's
    # tests/sim/test_walk.py shows it), and the sequencer's wrong-way check says so instead of "done"
    body = KinematicBody()
    seq = Sequencer(body)
    command = protocol.parse_command({"cmd": "step", "direction": "backward"})
    with pytest.raises(ValueError, match="cannot flip backward from flat"):
        seq.start(command)
    assert not seq.busy and body.log == []
    seq.refusal = lambda command: None  # what the push does, tried anyway
    seq.start(command)
    outcome, _ = run(seq, body)
    assert outcome == "failed: segment a turned over forward, not backward"
    assert body.flips.pitch["a"] == pytest.approx(math.pi) and body.flips.flips == 1  # over forward, face down
    assert seq.config["pose"] == "stacked" and seq.config["top"] == "a"
    assert (seq.flips_ok, seq.flips_failed) == (0, 1) and body.target["a"] == 0.0  # legs folded, no retry
