"""Dead reckoning from the IMUs, the flips and the wheel duties (gait/odometry.py), on scripted readings."""

import math

import pytest

from flipwalker.gait.estimator import Estimator
from flipwalker.gait.odometry import Odometry

G = 9.81
BIAS = (0.004, -0.006, 0.009)  # rad/s, a gyro's bias (within the twin's +-0.01)
SETTINGS = {"cycle_advance": 0.49, "drive_speed": 0.28}


class Imus:
    """Scripted IMU readings per segment and a clock; every gyro carries BIAS."""

    def __init__(self):
        self.t = 0.0
        self.acc = {"a": (0.0, 0.0, G), "b": (0.0, 0.0, G)}
        self.rate = {"a": (0.0, 0.0, 0.0), "b": (0.0, 0.0, 0.0)}

    def now(self):
        return self.t

    def imu(self, segment):
        return self.acc[segment], tuple(w + b for w, b in zip(self.rate[segment], BIAS))


def ticks(imus, est, odo, seconds, dt=0.02):
    for _ in range(round(seconds / dt)):
        imus.t += dt
        est.update()
        odo.update()


@pytest.fixture
def robot():
    imus = Imus()
    est = Estimator(imus)
    odo = Odometry(est, SETTINGS)
    ticks(imus, est, odo, 3.0)  # at rest: the biases are learned
    return imus, est, odo


def test_a_turn_on_the_spot_is_its_rate_times_its_time_the_bias_removed(robot):
    imus, est, odo = robot
    odo.wheels(-0.5, 0.5)
    imus.rate["a"] = imus.rate["b"] = (0.0, 0.0, 0.3)  # under STILL_RATE: still, but the wheels turn it
    ticks(imus, est, odo, 2.0)
    assert odo.yaw == pytest.approx(0.6, abs=0.01)
    assert (odo.x, odo.y) == (0.0, 0.0)  # a turn's mean duty is 0
    odo.wheels(0.0, 0.0)
    imus.rate["a"] = imus.rate["b"] = (0.0, 0.0, 0.0)
    ticks(imus, est, odo, 5.0)  # at rest the bias alone turns nothing
    assert odo.yaw == pytest.approx(0.6, abs=0.01)


def test_an_upside_down_segment_counts_the_same_yaw():
    imus = Imus()
    imus.acc["b"] = (0.0, 0.0, -G)  # stacked: b lies on a, face down
    est = Estimator(imus)
    odo = Odometry(est, SETTINGS)
    ticks(imus, est, odo, 3.0)
    odo.wheels(-0.5, 0.5)
    imus.rate["a"], imus.rate["b"] = (0.0, 0.0, 0.25), (0.0, 0.0, -0.25)  # one turn seen from both frames
    ticks(imus, est, odo, 2.0)
    assert est.pose == "stacked" and odo.yaw == pytest.approx(0.5, abs=0.01)


def test_a_drive_goes_drive_speed_times_duty_along_the_heading_and_not_with_the_wheels_up(robot):
    imus, est, odo = robot
    odo.yaw = math.radians(30)
    odo.wheels(0.5, 0.5)
    ticks(imus, est, odo, 2.0)
    assert math.hypot(odo.x, odo.y) == pytest.approx(0.28, abs=0.006)
    assert math.degrees(math.atan2(odo.y, odo.x)) == pytest.approx(30, abs=0.5)
    imus.acc["a"] = (0.0, 0.0, -G)  # a upside down on b: its wheels spin in the air
    x = odo.x
    ticks(imus, est, odo, 1.0)
    assert odo.x == x


def test_each_flip_that_lands_carries_a_quarter_cycle_and_a_flip_in_progress_turns_no_yaw(robot):
    imus, est, odo = robot
    for _ in range(4):
        odo.flipped(True)
    assert odo.x == pytest.approx(0.49) and odo.y == 0.0
    odo.flipped(False)
    assert odo.x == pytest.approx(0.49 * 3 / 4)
    for step in range(25):  # b turns over about its y axis at 2 pi rad/s, a lies still on the ground
        pitch = math.pi * (step + 1) / 25
        imus.acc["b"] = (-G * math.sin(pitch), 0.0, G * math.cos(pitch))
        imus.rate["b"] = (0.0, 2 * math.pi, 0.0)
        ticks(imus, est, odo, 0.02)
    assert abs(odo.yaw) < math.radians(0.5)


def test_reset_makes_here_the_origin(robot):
    _, _, odo = robot
    odo.flipped(True)
    odo.yaw = 1.0
    odo.reset()
    assert odo.pose() == {"x": 0.0, "y": 0.0, "yaw": 0.0}
