"""Every bad-input path of Design: each field negative, zero, NaN; RoM over 360 deg; leg below its mount."""

import math
from dataclasses import fields

import pytest

from flipwalker.design import MODEL_L, MODEL_S, Design, DesignError

NUMERIC = [f.name for f in fields(Design) if f.name not in ("name", "trial")]
MAY_BE_ZERO = {"idle_power"}


@pytest.mark.parametrize("name", NUMERIC)
@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_negative_or_non_finite_field_is_named(name, value):
    with pytest.raises(DesignError) as e:
        MODEL_L.with_(**{name: value})
    assert e.value.field == name and name in str(e.value) and "allowed" in str(e.value)


@pytest.mark.parametrize("name", [n for n in NUMERIC if n not in MAY_BE_ZERO])
def test_zero_field_is_named(name):
    with pytest.raises(DesignError) as e:
        MODEL_L.with_(**{name: 0.0})
    assert e.value.field == name


def test_idle_power_may_be_zero():
    assert MODEL_L.with_(idle_power=0.0).idle_power == 0.0


def test_range_of_motion_over_360_degrees():
    with pytest.raises(DesignError, match="servo_rom"):
        MODEL_L.with_(servo_rom=math.radians(361))
    assert MODEL_L.with_(servo_rom=2 * math.pi).theta_max == pytest.approx(math.pi)


def test_leg_shorter_than_its_mount():
    with pytest.raises(DesignError) as e:
        MODEL_L.with_(leg_length=0.02)  # d = 26.8 mm
    assert e.value.field == "leg_length" and "servo offset" in str(e.value)


@pytest.mark.parametrize("changes, name", [
    ({"r": 0.02}, "r"), ({"servo_offset": 0.11}, "leg_length"), ({"segment_length": 11.0}, "segment_length"),
    ({"mass": True}, "mass"), ({"leg_length": "long"}, "leg_length"),
])
def test_other_ranges(changes, name):
    with pytest.raises(DesignError) as e:
        MODEL_L.with_(**changes)
    assert e.value.field == name


def test_the_legs_must_fold_inside_their_segment():
    # d + L + R: Model L's 26.8 + 173.5 + 20 = 220.3 mm fit its 250 mm segment; 60 mm more do not
    MODEL_L.with_(leg_length=0.2032)
    with pytest.raises(DesignError, match="legs fold inside their segment") as e:
        MODEL_L.with_(leg_length=0.2335)
    assert e.value.field == "leg_length"


def test_presets_reproduce_table_1():
    assert (MODEL_S.segment_length, MODEL_L.segment_length) == (0.220, 0.250)  # one segment each (E8)
    assert MODEL_L.segment_thickness == pytest.approx(0.032)
    assert MODEL_S.servo_offset == MODEL_L.servo_offset == 0.0268
    assert (MODEL_S.leg_length, MODEL_L.leg_length) == (0.1435, 0.1735)
    assert (MODEL_S.trial.h_trial, MODEL_L.trial.h_trial) == (0.0425, 0.0780)
    assert MODEL_L.theta_max == pytest.approx(math.radians(135))
    assert MODEL_L.interface_distance == pytest.approx(0.032)


@pytest.mark.parametrize("mass", [1e-30, 0.009, 1000.5])
def test_mass_outside_the_range_of_such_robots_is_refused(mass):
    with pytest.raises(DesignError, match="mass") as info:
        MODEL_L.with_(mass=mass)
    assert "0.01 kg <= mass <= 1000 kg" in str(info.value)
