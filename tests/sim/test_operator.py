"""experiments.operator: the paper's teleoperated runs wait between commands; the robot's own runs do not."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker import experiments
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.experiments.harness import Conditions, conditions, under
from flipwalker.experiments.operator import PAUSE_S, SPREAD_S, Operator, operated


def test_an_operator_adds_its_waits_between_flips_and_nothing_else():
    own = experiments.run_flip(MODEL_L, cycles=1, seed=0)
    operated = experiments.run_flip(MODEL_L, cycles=1, seed=0, operator=2.0)
    assert own.operator_seconds == 0.0 and operated.operator_seconds == pytest.approx(3 * 2.0)  # 4 flips, 3 waits
    assert operated.sim_seconds == pytest.approx(own.sim_seconds + 6.0, abs=0.05)
    assert operated.distance_m == pytest.approx(own.distance_m, abs=2e-3)  # it waits at rest: the flips are the same
    assert operated.energy_j - own.energy_j == pytest.approx(MODEL_L.idle_power * 6.0, rel=0.05)  # the idle draw


def test_a_drawn_robot_has_an_operator_whose_waits_differ_but_repeat():
    waits = [Operator(PAUSE_S, seed).wait() for seed in (0, 0, 1)]
    assert waits[0] == waits[1] != waits[2]
    many = Operator(PAUSE_S, 3)
    drawn = [many.wait() for _ in range(200)]
    assert PAUSE_S - SPREAD_S <= min(drawn) < max(drawn) <= PAUSE_S + SPREAD_S
    assert Operator(PAUSE_S).wait() == PAUSE_S  # the mean operator, every time
    with under(Conditions(spread=True)):
        run = experiments.run_flip(MODEL_L, cycles=1, seed=4, operator=2.0)
    assert run.operator_seconds != pytest.approx(6.0) and 4.5 <= run.operator_seconds <= 7.5


@pytest.mark.parametrize("pause", [-1.0, 61.0, "2"])
def test_an_impossible_operator_is_refused(pause):
    with pytest.raises(ValueError, match="operator pause"):
        Operator(pause)


def test_run_operator_is_for_its_command_only_and_the_drive_ignores_it():
    result = CliRunner().invoke(app, ["run", "--nominal", "--operator", "1", "flat", "--cycles", "1", "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["operator_seconds"] == pytest.approx(3.0)  # the mean operator: 3 waits of 1 s
    assert conditions().operator_s == 0.0
    with under(Conditions(operator_s=1.0)):
        drive = experiments.run_drive(MODEL_L, distance=0.3)
    assert drive.operator_seconds == 0.0  # a held drive button is one command


def test_run_cot_puts_the_papers_run_beside_the_robots_own():
    result = CliRunner().invoke(app, ["run", "cot", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    own, operated = data["flip"], data["operated"]
    assert own["operator_seconds"] == 0.0 < operated["operator_seconds"]  # the shipped profile's operator waits
    assert operated["twin_speed_bl_per_s"] < own["twin_speed_bl_per_s"] and operated["twin_cot"] > own["twin_cot"]
    assert operated["paper_cot"] == own["paper_cot"] == 16.98


def test_an_operated_timeline_adds_a_wait_before_every_command_after_the_first():
    phases = [["bridge", 0.0, 3.2, "done"], ["reposition", 3.2, 4.2, "done"], ["flip", 4.2, 5.22, "done"]]
    timed = operated(phases, lambda name: 4 if name == "bridge" else 1, 2.0)
    assert timed == [["bridge", 0.0, 9.2, "done"], ["reposition", 11.2, 12.2, "done"], ["flip", 14.2, 15.22, "done"]]
    assert operated(phases, lambda name: 1, 0.0) == phases  # no operator: the twin's own times


def test_run_cot_also_walks_at_fig5s_pace_reusing_the_operated_run_where_it_waits_that_long():
    datasheet = experiments.cost_of_transport(MODEL_L, distance=0.3)
    fig5, operated = datasheet["fig5"], datasheet["operated"]
    assert fig5.pop("paper_speed_bl_per_s") is None  # Table 1's 0.2 BL/s is the maximum, not this run's pace
    assert operated.pop("paper_speed_bl_per_s") == 0.2 and fig5 == operated and operated["operator_seconds"] > 0
    quick = experiments.cost_of_transport(MODEL_L, distance=0.3, operator=0.5)
    fig5, operated = quick["fig5"], quick["operated"]
    assert operated["operator_seconds"] > 0 and fig5["operator_seconds"] == pytest.approx(
        PAUSE_S / 0.5 * operated["operator_seconds"])  # the same flips, each wait Fig. 5's
    assert fig5["idle_energy_j"] > operated["idle_energy_j"] and fig5["twin_cot"] > operated["twin_cot"]
    assert set(quick) == {"flip", "operated", "fig5", "drive"}
