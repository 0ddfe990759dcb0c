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


@pytest.mark.parametrize("design", [MODEL_L, MODEL_S], ids=["L", "S"])
def test_pushed_slowly_the_legs_lift_the_segment_upright_just_up_to_eq_3s_height(design):
    # eq. (3) is a static reach: the leg at its cut-off angle still touches the floor with the segment
    # upright. With the servo slowed to 0.5 rad/s (no kinetic energy to speak of) the twin agrees, with h
    # read where eq. (3) states it, as the segment stands upright: the push tilts the deck segment back
    # over the edge, 17-19 mm lower than at rest. The rounded leg tip adds some reach; at the DS3225's
    # 7 rad/s the flip's speed carries it far higher (the search above)
    reach = experiments.static_reach(design)
    assert reach["upright_m"] is not None and reach["short_m"] is not None
    assert reach["upright_m"] < reach["short_m"]
    assert reach["eq3_m"] - 0.002 < reach["upright_m"] < reach["eq3_m"] + 0.0045 < reach["short_m"] + 0.0045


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
