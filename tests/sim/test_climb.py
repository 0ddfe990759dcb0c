"""The twin's climbs: eq. (3)'s flip from a ledge, walking up a step, and the searches for the highest."""

import math

import pytest

from flipwalker import experiments
from flipwalker.design.climbing import climbing_height
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.sim.model import geometry
from flipwalker.sim.terrain import Ledge, Step


def test_a_low_ledge_is_climbed_and_h_is_measured_on_the_settled_pose():
    low = experiments.run_climb(MODEL_L, drop=0.03)
    assert low.climbed and low.outcome == "done", low
    hinge_above_deck = low.climb_height_m - low.drop_m  # the interface centre sits about t/2 above the deck
    assert hinge_above_deck == pytest.approx(geometry(MODEL_L).end_radius, abs=0.004)
    assert 4 < low.hang_deg < 12  # the trailing 250 mm segment hangs from the hinge down to the floor


def test_a_ledge_far_above_eq_3_is_not_climbed_and_says_why():
    high = experiments.run_climb(MODEL_L, drop=0.14)
    assert not high.climbed and high.outcome.startswith("failed: "), high


def test_a_ledge_too_deep_to_hang_from_is_a_failed_set_up_not_a_failed_climb():
    # Model S (220 mm segments) off a 250 mm ledge: the hanging segment drags the robot over the edge; off
    # 200 mm it hangs nearly vertical, beyond what the gait reads as lying
    deep = experiments.run_climb(MODEL_S, drop=0.25)
    assert not deep.climbed and deep.outcome == "failed: the hanging segment pulled the robot off the deck"
    steep = experiments.run_climb(MODEL_S, drop=0.2)
    assert not steep.climbed and "steeper than the gait reads as lying" in steep.outcome


@pytest.mark.parametrize("design", [MODEL_S, MODEL_L], ids=["S", "L"])
def test_the_search_brackets_the_highest_climb(design):
    found = experiments.measured_climbing_height(design, scan=0.02, resolution=0.004)
    h, failed = found["climb_height_m"], found["failed_height_m"]
    assert h is not None and failed is not None and h < failed < h + 0.006  # resolution in the ledge
    runs = found["runs"]
    assert all(r["climbed"] for r in runs if r["climb_height_m"] <= h)  # everything below was climbed
    assert found["failure"].startswith("failed: ")
    # the DS3225's speed flings the segment past eq. (3)'s static reach (1.7x; the next test checks the reach)
    assert climbing_height(design) < h < 2 * climbing_height(design)


@pytest.mark.parametrize("drop", [-0.01, Ledge.MAX_DROP + 0.01, math.nan, math.inf])
def test_a_ledge_out_of_range_is_a_clear_error(drop):
    with pytest.raises(ValueError, match="ledge drop"):
        Ledge(drop, 0.0)


def _slow_push(design, drop, seconds=9.0):
    """Push the hanging segment with its legs held at the gait's push angle: (the highest its axis gets
    above the horizontal, deg (90: upright over the hinge), the hinge's height then, m)."""
    from flipwalker.sim import Twin, gait_settings

    g = geometry(design)
    twin = Twin(design, terrain=Ledge(drop, -g.e - 0.25 * g.end_radius))
    twin.advance(1.0)  # hang and settle
    twin.set_leg("b", gait_settings(design)["push_angle"])
    a, b, best, hinge = twin.model.body("a").id, twin.model.body("b").id, -90.0, None
    for _ in range(int(seconds / 0.02)):
        twin.advance(0.02)
        away = -twin.data.xmat[b].reshape(3, 3)[:, 0]  # from the hinge toward b's far end
        angle = math.degrees(math.atan2(away[2], -away[0]))
        if angle > best:
            best = angle
            hinge = float((twin.data.xpos[a] + twin.data.xmat[a].reshape(3, 3) @ [-g.e, 0, 0])[2]) + drop
    return best, hinge


@pytest.mark.parametrize("design, drops", [(MODEL_L, (0.065, 0.07, 0.075, 0.08)),
                                           (MODEL_S, (0.045, 0.05, 0.055, 0.06))], ids=["L", "S"])
def test_pushed_slowly_the_legs_lift_the_segment_upright_just_up_to_eq_3s_height(design, drops):
    # eq. (3) is a static reach: the leg at its cut-off angle still touches the floor with the segment
    # upright. With the servo slowed to 0.5 rad/s (no kinetic energy to speak of) the twin agrees, with h
    # read where eq. (3) states it, as the segment stands upright: the push tilts the deck segment back
    # over the edge, 17-19 mm lower than at rest. Measured: upright with the hinge up to 68.8 (L) / 51.7
    # (S) mm, not at 73.9 / 56.7, against eq. (3) at the gait's push angle 68.9 / 48.4 (the leg tip adds
    # reach); at the DS3225's 7 rad/s the flip's speed carries it far higher (the search above)
    from flipwalker.design.climbing import height
    from flipwalker.sim import gait_settings

    slow = design.with_(name="slow servo", servo_no_load_speed=0.5)
    eq3 = height(slow.servo_offset, slow.leg_length, theta=gait_settings(slow)["push_angle"],
                 interface=slow.interface_distance)
    pushes = [_slow_push(slow, drop) for drop in drops]
    upright = [h for angle, h in pushes if angle >= 90.0]
    short = [h for angle, h in pushes if angle < 90.0]
    assert upright and short and max(upright) < min(short)
    assert eq3 - 0.002 < max(upright) < eq3 + 0.0045 < min(short) + 0.0045


def test_walking_up_a_low_step_ends_with_both_segments_on_top_and_a_high_one_fails():
    low = experiments.run_step(MODEL_L, height=0.03, approach=0.08)
    assert low.climbed and low.outcome == "done" and low.flips_failed == 0, low
    high = experiments.run_step(MODEL_L, height=0.15, approach=0.08)
    assert not high.climbed and high.outcome.startswith("failed: "), high


def test_the_step_search_finds_a_height_between_its_last_climb_and_first_failure():
    found = experiments.highest_step(MODEL_S, approaches=(0.08,), scan=0.02, resolution=0.005)
    h, failed = found["height_m"], found["failed_height_m"]
    assert found["approach_m"] == 0.08 and found["by_approach"] == {0.08: h}
    assert h is not None and failed is not None and h < failed <= h + 0.005 + 1e-9
    assert all(r["climbed"] for r in found["runs"] if r["height_m"] <= h)


@pytest.mark.parametrize("height", [0.0, -0.01, Step.MAX_HEIGHT + 0.01, math.nan])
def test_a_step_out_of_range_is_a_clear_error(height):
    with pytest.raises(ValueError, match="step height"):
        Step(height, 0.1)
