"""sim.trials: a seed draws a physical robot; the datasheet robot stays the nominal one, bit for bit."""

import json
import math

import pytest
from typer.testing import CliRunner

from flipwalker import experiments
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.experiments.harness import Conditions, conditions, mean_interval, rate_interval, under
from flipwalker.sim import Twin, trials

STEP = {"cmd": "step", "direction": "forward"}


def test_a_draw_stays_in_its_ranges_and_differs_by_seed_but_not_by_call():
    one, again, other = trials.draw(3), trials.draw(3), trials.draw(4)
    assert one == again and one != other and set(one) == set(trials.NOMINAL)
    for p in trials.PARAMETERS:
        assert p.low <= one[p.name] <= p.high and p.source
        assert p.low <= p.nominal <= p.high  # the datasheet robot is one the build can give
    with pytest.raises(ValueError, match="trial friction = 2.0: allowed 0.8 to 1.2"):
        trials.check({**one, "friction": 2.0})
    with pytest.raises(ValueError, match="a trial names"):
        trials.check({"friction": 1.0})


def test_the_drawn_parameters_reach_the_model():
    plain, drawn = Twin(MODEL_S), Twin(MODEL_S, trial={**trials.NOMINAL, "mass_b": 1.03, "servo_torque_a": 0.9,
                                                      "wheel_left": 1.1, "heading": math.radians(2.0)})
    b, servo = plain.model.body("b").id, plain.model.actuator("servo_a").id
    assert drawn.model.body_mass[b] == pytest.approx(1.03 * plain.model.body_mass[b])
    assert drawn.model.actuator_forcerange[servo][1] == pytest.approx(0.9 * plain.model.actuator_forcerange[servo][1])
    yaw = [2 * math.atan2(t.data.xquat[t.model.body("a").id][3], t.data.xquat[t.model.body("a").id][0])
           for t in (plain, drawn)]
    assert yaw[1] - yaw[0] == pytest.approx(math.radians(2.0), abs=2e-3)  # set down turned, it settles so


def test_the_nominal_trial_is_the_datasheet_twin_bit_for_bit():
    plain, nominal = Twin(MODEL_S, seed=2), Twin(MODEL_S, seed=2, trial=dict(trials.NOMINAL))
    for twin in (plain, nominal):
        twin.set_leg("a", 1.0)
        twin.advance(0.5)
    assert plain.data.qpos.tolist() == nominal.data.qpos.tolist() and plain.power.energy == nominal.power.energy


def test_seeds_are_physical_trials_only_when_asked():
    datasheet = [experiments.run_flip(MODEL_L, cycles=1, seed=s) for s in (0, 1)]
    assert datasheet[0].distance_m == datasheet[1].distance_m and datasheet[0].trial is None
    with under(Conditions(spread=True)):
        drawn = [experiments.run_flip(MODEL_L, cycles=1, seed=s) for s in (0, 1, 0)]
    assert drawn[0].distance_m != drawn[1].distance_m and drawn[0].trial == trials.draw(0)
    assert drawn[0].distance_m == drawn[2].distance_m  # a trial is reproducible from its seed
    assert all(r.flips_failed == 0 for r in drawn)


def test_run_spread_prints_the_rates_and_means_with_their_intervals():
    out = CliRunner().invoke(app, ["run", "--spread", "flat", "--cycles", "1", "--seeds", "3"])
    assert out.exit_code == 0, out.output
    assert conditions() == Conditions()  # the command's robots were its own
    assert "3 of 3 done (44-100 % at 95 %)" in out.output and "mean speed" in out.output
    low, high = [float(x) for x in out.output.split("mean speed")[1].split("(")[1].split(" at")[0].split("-")]
    assert low < high  # three robots, three speeds


def test_the_intervals_are_wilson_and_student():
    assert rate_interval(5, 5) == pytest.approx((0.5655, 1.0), abs=1e-4)
    assert rate_interval(0, 2) == pytest.approx((0.0, 0.6576), abs=1e-4)
    assert rate_interval(4, 5) == pytest.approx((0.3755, 0.9638), abs=1e-4)
    mean, low, high = mean_interval([1.0, 2.0, 3.0])
    assert (mean, low, high) == pytest.approx((2.0, 2.0 - 4.303 / math.sqrt(3), 2.0 + 4.303 / math.sqrt(3)))
    assert mean_interval([0.5]) == (0.5, 0.5, 0.5)


def test_by_default_two_seeds_of_run_flat_are_two_robots_and_nominal_is_one():
    def distance(*group, seed):
        result = CliRunner().invoke(app, ["run", *group, "flat", "--cycles", "1", "--seed", str(seed), "--json"])
        assert result.exit_code == 0, result.output
        return json.loads(result.output)["distance_m"]

    assert distance(seed=0) != distance(seed=1)  # two physical trials
    assert distance(seed=0) == distance(seed=0)  # each reproducible from its seed
    assert distance("--nominal", seed=0) == distance("--nominal", seed=1)  # the mean robot, twice
