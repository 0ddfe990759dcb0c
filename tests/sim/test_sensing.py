"""The twin senses what the robot senses: its legs read the firmware's open-loop estimate (the DS3225 reports
nothing) and its wheels the duty's estimate (no encoders), unless asked for the physics' values; and the gait
still walks the floor and the rocks on those readings."""

import math
from pathlib import Path

import pytest

from flipwalker import experiments, protocol
from flipwalker.design import DesignError
from flipwalker.design.params import MODEL_L
from flipwalker.gait.open_loop import ServoEstimate
from flipwalker.sim import Twin
from flipwalker.sim.power import tt_motor

STEP = {"cmd": "step", "direction": "forward"}


def test_the_legs_read_the_firmwares_estimate_not_the_physics():
    twin = Twin()
    assert twin.sensing == "robot" and MODEL_L.servo_no_load_speed == pytest.approx(math.radians(400))
    # the schedule of tests/firmware/test_fw_drivers.py's servo at 400 deg/s, with the same readings
    twin.set_leg("a", math.radians(90))
    twin.advance(0.1)
    assert math.degrees(twin.leg_angle("a")) == pytest.approx(40, abs=1e-6)
    assert abs(math.degrees(twin.true_leg_angle("a")) - 40) > 1  # the physics' leg is somewhere else
    twin.set_leg("a", math.radians(-90))  # reverses from where the estimate is
    twin.advance(0.05)
    assert math.degrees(twin.leg_angle("a")) == pytest.approx(20, abs=1e-6)
    twin.advance(1.0)
    assert math.degrees(twin.leg_angle("a")) == pytest.approx(-90, abs=1e-6)
    assert twin.leg_angle("b") == 0.0  # never commanded: folded
    twin.reset()
    assert twin.leg_angle("a") == 0.0


def test_the_estimate_is_one_piece_of_code():
    estimate = ServoEstimate(math.radians(400))
    estimate.command(math.radians(90), 0.0)
    assert math.degrees(estimate.angle(0.1)) == pytest.approx(40)
    with pytest.raises(ValueError, match="speed"):
        ServoEstimate(0.0)
    driver = (Path(__file__).resolve().parents[2] / "firmware" / "drivers" / "servo.py").read_text()
    assert "ServoEstimate(" in driver and "copysign" not in driver  # the firmware's, not a copy of it


@pytest.mark.parametrize("encoders", [False, True])
def test_wheel_speeds_are_the_duty_estimate_unless_encoders_are_fitted(encoders):
    twin = Twin(MODEL_L.with_(wheel_encoders=encoders))
    twin.set_wheels(0.5, -0.5)
    twin.advance(0.3)
    left, right = twin.wheel_speeds()
    no_load = tt_motor()[1]
    physics = tuple(float(twin.data.joint(n).qvel[0]) for n in ("wheel_left", "wheel_right"))
    if encoders:  # the wheel joints' speeds: loaded, well below the no-load line
        assert (left, right) == physics and abs(left) < 0.4 * no_load
    else:
        assert (left, right) == (0.5 * no_load, -0.5 * no_load) != physics


def test_measured_sensing_reads_the_physics():
    twin = Twin(sensing="measured")
    twin.set_leg("a", math.radians(90))
    twin.set_wheels(0.5, 0.5)
    twin.advance(0.1)
    assert twin.leg_angle("a") == twin.true_leg_angle("a")
    assert twin.wheel_speeds() == tuple(float(twin.data.joint(n).qvel[0]) for n in ("wheel_left", "wheel_right"))


def test_bad_sensing_and_encoders_are_refused():
    with pytest.raises(ValueError, match="sensing must be 'robot' or 'measured'"):
        Twin(sensing="perfect")
    with pytest.raises(DesignError, match="wheel_encoders"):
        MODEL_L.with_(wheel_encoders=1)


@pytest.mark.parametrize("terrain, low, high", [("floor", 1.9, 2.05), ("rocks", 1.75, 2.2)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_gait_walks_on_the_robots_sensing(terrain, low, high, seed):
    gap = []
    run = experiments.Run(MODEL_L, terrain=terrain, seed=seed,
                          frame_hook=lambda t: gap.append(abs(t.leg_angle("a") - t.true_leg_angle("a"))))
    assert run.twin.sensing == "robot"
    x0 = run.twin.centroid()[0]
    outcomes = [run.command(STEP, timeout=20.0) for _ in range(8)]
    assert outcomes == [protocol.DONE] * 8 and run.sequencer.flips_failed == 0
    advance = (run.twin.centroid()[0] - x0) / 2 / MODEL_L.segment_length
    assert low < advance < high, advance  # segment lengths per cycle (kinematic ideal: 2; stones add or take)
    assert max(gap) > math.radians(10)  # it walked on the estimate, which is not where the legs were


def test_the_firmware_estimates_wheel_speed_with_the_twins_motor():
    # the robot has no wheel encoders: both bodies report duty x no-load speed, with one motor's figure
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "firmware" / "config.py"
    spec = importlib.util.spec_from_file_location("firmware_config", path)
    config = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(config)
    assert config.DEFAULTS["wheel_rad_s"] == pytest.approx(tt_motor()[1], abs=0.005)
