"""gait/wheels.py's Traction on robots whose motors draw another current per torque (sim.profile's
wheel_stall_current): the level floor's share moves with the motors, and a drive_level measured on the robot
(`flipwalker run drive_level`) keeps the watch reading a level drive as rolling."""

import pytest

from flipwalker.design.params import MODEL_L
from flipwalker.experiments.drive import drive_level, run_drive
from flipwalker.experiments.harness import Conditions, under
from flipwalker.gait.settings import DEFAULTS
from flipwalker.gait.wheels import Traction
from flipwalker.sim.profile import DATASHEET

LOW_CURRENT = {**DATASHEET, "wheel_stall_current": 0.4}  # a 0.6 A stall current, the TT tables' lowest


def verdicts(level):
    """What a Traction made at the drive's start with `level` says over a 1 m level drive."""
    said, watch = [], []

    def read(run):
        body = run.sequencer.body
        watch[:] = watch or [Traction(body.now(), level)]
        said.append(watch[0].update(body.now(), body.battery()[1], 0.0))

    assert run_drive(MODEL_L, 1.0, watch=read).outcome == "done"
    return {v for v in said if v is not None}


def test_the_datasheet_robots_level_is_the_watches_own():
    with under(Conditions(profile=DATASHEET)):
        share, speed, outcome = drive_level(MODEL_L)
    assert outcome == "done" and share == pytest.approx(Traction.LEVEL, abs=0.03)
    assert speed == pytest.approx(DEFAULTS["drive_speed"], rel=0.05)  # the speed its dead reckoning carries


def test_a_robot_with_other_motors_needs_its_own_level_and_rolls_with_it():
    with under(Conditions(profile=LOW_CURRENT)):
        share, _, _ = drive_level(MODEL_L)
        assert share > Traction.DRAG  # its level floor reads above "dragging" at the datasheet's level
        assert "dragging" in verdicts(Traction.LEVEL)
        assert verdicts(share) == {"rolling"}


def test_a_profile_that_names_its_level_runs_the_gait_with_it():
    from flipwalker.sim.profile import sequencer_settings

    assert sequencer_settings(MODEL_L, {**LOW_CURRENT, "drive_level": 0.74})["drive_level"] == 0.74
    assert "drive_level" not in sequencer_settings(MODEL_L, LOW_CURRENT)  # unnamed: the gait's default,
    assert DEFAULTS["drive_level"] == Traction.LEVEL  # the level FREE and DRAG were read at


def test_the_shipped_profile_names_its_own_mean_robots_level():
    from flipwalker.sim.profile import DEFAULT, load

    shipped = load(DEFAULT)
    with under(Conditions(profile=shipped)):
        share, _, outcome = drive_level(MODEL_L)
    assert outcome == "done" and share == pytest.approx(shipped["drive_level"], abs=0.005)
    assert abs(share - Traction.LEVEL) > 0.02  # not the datasheet twin's level: it had to be measured
