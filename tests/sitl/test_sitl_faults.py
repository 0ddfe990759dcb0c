"""Each fault of sitl.faults, injected into the firmware's walk or drive: its answer, measured against what
firmware/README.md promises (motion stopped and why, the wheels at 0 within the deadman, the watchdog's
reset within WDT_MS and the board back, folded, saying why)."""

import io

import pytest

from flipwalker import protocol
from flipwalker.design.params import MODEL_L
from flipwalker.sitl.faults import FAULTS, STRETCH_S
from flipwalker.sitl.session import Session

TICK = 1.0 / protocol.GAIT_HZ
WDT_S = 2.0  # firmware/main.py's WDT_MS


def _fault(name):
    with Session(MODEL_L, seed=0, lockstep=True) as session:
        return session.fault(name, serial=io.StringIO())


def test_every_fault_is_tested_here():
    assert set(FAULTS) == {"imu_nack", "imu_stuck", "brownout", "servo_stall", "loop_overrun", "wifi_lost",
                           "watchdog_reset"}


@pytest.mark.parametrize("name, why", [("imu_nack", "OSError"), ("imu_stuck", "fell back"),
                                       ("servo_stall", "fell back")])
def test_a_sensor_or_servo_that_fails_mid_flip_fails_the_step_and_says_why(name, why):
    report = _fault(name)
    assert report["outcome"].startswith(protocol.FAILED) and why in report["outcome"], report
    assert why in report["last_error"] and report["boots"] == 1
    if name == "imu_nack":  # a read that raises is seen at the next tick
        assert report["outcome_after_s"] <= 2 * TICK + 1e-9
    else:  # a sensor that lies, or a leg that does not move, only once the flip has timed out and been retried
        assert 1.0 < report["outcome_after_s"] < 4.0


def test_a_brownout_cancels_the_step_at_once_for_low_battery():
    report = _fault("brownout")
    assert report["outcome"].startswith(protocol.CANCELLED) and "low battery" in report["outcome"], report
    assert report["outcome_after_s"] <= 3 * TICK + 1e-9
    assert report["last_error"].startswith("low battery")


def test_a_loop_that_overruns_its_tick_keeps_walking_and_feeding_the_watchdog():
    report = _fault("loop_overrun")
    assert report["outcome"] == protocol.DONE, report
    assert STRETCH_S <= report["longest_feed_gap_s"] < WDT_S
    assert report["boots"] == 1 and report["reset_after_s"] is None


def test_wifi_lost_mid_drive_stops_the_wheels_within_the_deadman():
    report = _fault("wifi_lost")
    assert report["link"].startswith("lost")
    keepalive = protocol.DEADMAN_S / 3  # the last sign of life came up to one keepalive before the loss
    assert protocol.DEADMAN_S - keepalive <= report["wheels_zero_after_s"] <= protocol.DEADMAN_S + 2 * TICK, report


def test_a_hang_mid_flip_resets_the_board_within_the_watchdog_and_it_comes_back_folded_saying_so():
    report = _fault("watchdog_reset")
    assert WDT_S <= report["reset_after_s"] <= WDT_S + 2 * TICK, report
    assert report["boots"] == 2 and report["answers_after_s"] - report["reset_after_s"] < 0.5
    after = report["after_reset"]
    assert after["legs"] == {"a": 0.0, "b": 0.0} and after["current"] is None and after["estop"] is False
    assert after["mode"] == "error" and "WDT_RESET" in after["last_error"], after  # machine.reset_cause()
