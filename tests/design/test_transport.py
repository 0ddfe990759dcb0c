"""Eq. (17) and the energies and powers that the paper's CoT measurements imply for Model L."""

import math

import pytest

from flipwalker.design import MODEL_L, MODEL_S, DesignError
from flipwalker.design import transport


def test_cot_round_trip_by_hand():
    # 100 J to move 1 kg over 2 m: 100 / (1 * 9.81 * 2) = 5.0968...
    assert transport.cost_of_transport(100.0, 1.0, 2.0) == pytest.approx(100 / 19.62)
    assert transport.energy(transport.cost_of_transport(42.0, 0.7, 3.0), 0.7, 3.0) == pytest.approx(42.0)


def test_model_l_predictions_by_hand():
    flip, drive = transport.predictions(MODEL_L)
    weight_distance = 0.77778 * 9.81 * 2.5  # 19.0751 N m
    assert flip.energy == pytest.approx(16.98 * weight_distance)
    assert drive.energy == pytest.approx(3.27 * weight_distance)
    assert (round(flip.energy, 1), round(drive.energy, 1)) == (323.9, 62.4)
    assert flip.duration == pytest.approx(2.5 / (0.2 * 0.25))  # 50 s
    assert drive.duration == pytest.approx(2.5 / (0.95 * 0.25))  # 10.5 s
    assert flip.mean_power == pytest.approx(flip.energy / 50.0)
    assert flip.idle_energy == pytest.approx(2.58 * 50.0)
    # Flipping costs more energy per metre but its mean power is of the same order as driving.
    assert flip.energy > 5 * drive.energy and 0.5 < flip.mean_power / drive.mean_power < 2


@pytest.mark.parametrize("args, name", [
    ((-1.0, 1.0, 1.0), "energy"), ((1.0, 0.0, 1.0), "mass"), ((1.0, 1.0, 0.0), "distance"),
    ((1.0, math.nan, 1.0), "mass"), ((1.0, 1.0, -2.0), "distance"),
])
def test_cot_rejects_bad_input(args, name):
    with pytest.raises(DesignError) as e:
        transport.cost_of_transport(*args)
    assert e.value.field == name


def test_predictions_need_measured_speeds():
    with pytest.raises(DesignError, match="trial"):
        transport.predictions(MODEL_S.with_(trial=None))
