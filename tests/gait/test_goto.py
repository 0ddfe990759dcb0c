"""goto's arithmetic (gait/goto.py): the distance and bearing from an odometry pose, the way still to go
along the heading, and the next leg it plans (arrived, turn first, back onto a goal close behind), and the
command as the protocol takes it. The walks themselves are the twin's: tests/sim/test_goto_runs.py."""

import math

import pytest

from flipwalker import protocol
from flipwalker.gait.goto import AIM, ARRIVED_M, BACK_M, aim, along, goto, plan, wrapped
from flipwalker.gait.maneuvers import MANEUVERS as OTHERS
from flipwalker.gait.sequencer import MANEUVERS


def pose(x=0.0, y=0.0, yaw=0.0):
    return {"x": x, "y": y, "yaw": yaw}


def test_the_bearing_is_measured_from_the_heading_counter_clockwise():
    distance, off = aim(pose(), (2.0, 1.0))
    assert distance == pytest.approx(math.sqrt(5.0)) and off == pytest.approx(math.atan2(1.0, 2.0))
    assert aim(pose(yaw=math.pi / 2), (1.0, 0.0))[1] == pytest.approx(-math.pi / 2)  # facing +y: it lies right
    assert aim(pose(1.0, 1.0, 0.0), (0.0, 1.0))[1] == pytest.approx(math.pi)  # straight behind: +pi, not -pi


def test_wrapped_angles_lie_in_minus_pi_to_pi():
    for angle in (0.0, 3.0, -3.0, 7.0, -7.0, 100.0):
        w = wrapped(angle)
        assert -math.pi < w <= math.pi and math.cos(w) == pytest.approx(math.cos(angle))
        assert math.sin(w) == pytest.approx(math.sin(angle), abs=1e-12)


def test_along_is_what_is_left_along_the_heading_and_negative_once_past():
    assert along(pose(yaw=0.0), (2.0, 1.0)) == pytest.approx(2.0)
    assert along(pose(3.0, 0.0, 0.0), (2.0, 1.0)) == pytest.approx(-1.0)
    assert along(pose(yaw=math.pi / 2), (2.0, 1.0)) == pytest.approx(1.0)


def test_within_the_arrival_distance_there_is_no_further_leg():
    assert plan(pose(1.99, 1.0 + 0.9 * ARRIVED_M), (2.0, 1.0)) is None
    assert plan(pose(2.0, 1.0 - 1.1 * ARRIVED_M), (2.0, 1.0)) is not None


def test_a_goal_off_the_heading_is_turned_toward_and_one_nearly_ahead_is_not():
    back, turn = plan(pose(), (2.0, 1.0))
    assert not back and turn == pytest.approx(math.atan2(1.0, 2.0))
    back, turn = plan(pose(), (2.0, 2.0 * math.tan(0.9 * AIM)))
    assert not back and turn == 0.0
    back, turn = plan(pose(), (0.5, -2.0))  # far off to the right: a right turn, then forward
    assert not back and turn == pytest.approx(math.atan2(-2.0, 0.5))


def test_a_goal_close_behind_is_backed_onto_and_one_far_behind_is_turned_to():
    back, turn = plan(pose(), (-0.5 * BACK_M, 0.0))
    assert back and turn == 0.0  # straight behind: no turn at all, the wheels back onto it
    back, turn = plan(pose(), (-0.5 * BACK_M, 0.1))  # behind and a little left: the rear turns to face it
    assert back and turn == pytest.approx(wrapped(math.atan2(0.1, -0.5 * BACK_M) - math.pi))
    back, turn = plan(pose(), (-2.0 * BACK_M, 0.0))
    assert not back and abs(turn) == pytest.approx(math.pi)


def test_goto_is_a_command_with_its_goal_in_metres_and_the_flip_way_by_default():
    command = protocol.parse_command({"cmd": "goto", "x": 2.0, "y": -1.0})
    assert command["way"] == protocol.GOTO_WAYS[0] == "flip"
    assert protocol.parse_command({"cmd": "goto", "x": 0, "y": 0, "way": "travel"})["way"] == "travel"
    for bad in ({"cmd": "goto", "x": 2.0}, {"cmd": "goto", "x": 2.0, "y": 1e3},
                {"cmd": "goto", "x": 2.0, "y": 0.0, "way": "hop"}):
        with pytest.raises(protocol.ProtocolError):
            protocol.parse_command(bad)
    assert "goto" in protocol.MANEUVER_COMMANDS and MANEUVERS["goto"] is goto
    assert {k: v for k, v in MANEUVERS.items() if k != "goto"} == OTHERS  # the others, unchanged
