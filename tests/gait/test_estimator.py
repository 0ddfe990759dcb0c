"""The configuration estimate from two IMUs: flat, stacked, flipping with progress, and who leads."""

import math

import pytest

from flipwalker.gait.estimator import Estimator

G = 9.81


class Imus:
    """Scripted IMU readings per segment and a clock."""

    def __init__(self):
        self.t = 0.0
        self.reading = {"a": ((0, 0, G), (0, 0, 0)), "b": ((0, 0, G), (0, 0, 0))}

    def now(self):
        return self.t

    def imu(self, segment):
        return self.reading[segment]


def gravity(pitch):
    """The specific force a segment turned by `pitch` about +y reads (a real accelerometer's sign)."""
    return (-G * math.sin(pitch), 0, G * math.cos(pitch))


def turn(imus, est, segment, start, stop, seconds=0.5, dt=0.02):
    """Turn `segment` about its y axis from pitch `start` to `stop` (rad), feeding the estimator."""
    n = int(seconds / dt)
    rate = (stop - start) / seconds
    for i in range(1, n + 1):
        imus.t += dt
        p = start + (stop - start) * i / n
        imus.reading[segment] = (gravity(p), (0, rate, 0))
        est.update()
    imus.reading[segment] = (gravity(stop), (0, 0, 0))
    imus.t += dt
    est.update()


def test_flat_at_rest_with_a_in_front():
    est = Estimator(Imus())
    assert est.config() == {"pose": "flat", "top": None, "lead": "a", "progress": 0.0}


def test_a_forward_cycle_is_followed_and_the_lead_changes_after_each_second_flip():
    imus = Imus()
    est = Estimator(imus)
    turn(imus, est, "b", 0.0, math.pi * 0.5)
    assert est.pose == "flipping" and est.config()["progress"] == pytest.approx(0.5, abs=0.05)
    turn(imus, est, "b", math.pi * 0.5, math.pi)
    assert est.config() == {"pose": "stacked", "top": "b", "lead": None, "progress": 0.0}
    turn(imus, est, "b", -math.pi, 0.0)  # on over the front pair, still turning the same way
    assert est.config() == {"pose": "flat", "top": None, "lead": "b", "progress": 0.0}
    turn(imus, est, "a", 0.0, math.pi)
    turn(imus, est, "a", -math.pi, 0.0)
    assert est.config()["lead"] == "a"


def test_progress_counts_from_the_tilt_the_segment_rested_at():
    # hanging 15 degrees off a ledge, back against its flip: upright is 105 degrees of turn away, not 90
    imus = Imus()
    imus.reading["b"] = (gravity(math.radians(-15)), (0, 0, 0))
    est = Estimator(imus)
    assert est.pose == "flat"
    turn(imus, est, "b", math.radians(-15), math.radians(75))
    assert est.pose == "flipping" and est.progress("b") == pytest.approx(75 / 180, abs=0.01)
    turn(imus, est, "b", math.radians(75), math.radians(90))
    assert est.progress("b") == pytest.approx(0.5, abs=0.01)


def test_a_segment_that_falls_back_leaves_the_lead_alone():
    imus = Imus()
    est = Estimator(imus)
    turn(imus, est, "b", 0.0, 0.8)
    turn(imus, est, "b", 0.8, 0.0)
    assert est.config() == {"pose": "flat", "top": None, "lead": "a", "progress": 0.0}


def test_a_segment_turned_back_off_the_stack_lands_behind_so_the_other_leads():
    # the turn's direction must survive the tick on which the landed segment comes to rest
    imus = Imus()
    est = Estimator(imus)
    turn(imus, est, "b", 0.0, math.pi)
    assert est.config()["top"] == "b"
    turn(imus, est, "b", math.pi, 0.0)  # back where it came from, over the rear pair
    assert est.config() == {"pose": "flat", "top": None, "lead": "a", "progress": 0.0}
    turn(imus, est, "a", 0.0, -math.pi)  # a backward step: a turns back onto b...
    turn(imus, est, "a", -math.pi, -2 * math.pi)  # ...and on over b's rear pair: b now leads
    assert est.config()["lead"] == "b"


def test_quiet_counts_from_the_first_pair_of_still_readings_and_a_bounce_or_a_rock_restarts_it():
    imus = Imus()
    est = Estimator(imus)
    for _ in range(3):
        imus.t += 0.02
        est.update()
    assert est.quiet_for() == pytest.approx(0.04)  # the first reading has nothing to compare with
    imus.reading["b"] = ((0, 0, G + 1.0), (0, 0, 0))  # a landing's jolt: still by STILL_ACC, not quiet
    imus.t += 0.02
    est.update()
    assert est.pose == "flat" and est.quiet_for() == 0.0
    imus.t += 0.02
    est.update()
    assert est.quiet_for() == 0.0  # quiet begins at this reading, as steady as the one before
    imus.reading["a"] = ((0, 0, G), (0, 0.2, 0))  # rocking on a stone: still (< 0.35 rad/s), not quiet
    imus.t += 0.02
    est.update()
    assert est.pose == "flat" and est.quiet_for() == 0.0
