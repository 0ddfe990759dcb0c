"""`flipwalker serve --spread`: the served twin's robot is one drawn from the build's ranges (sim.trials), as a
`run` seed's is; --nominal, the default, the mean robot."""

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.cli.serve import _twin_robot
from flipwalker.design.params import MODEL_L
from flipwalker.server.runner import TwinRunner
from flipwalker.sim.physics import robot_seed
from flipwalker.sim.profile import DATASHEET, DEFAULT, load
from flipwalker.sim.trials import draw

runner = CliRunner()


def test_the_served_robot_is_the_drawn_one_of_its_seed_and_each_of_a_world_its_own():
    profile, trials = _twin_robot(None, None, True, 5, 2)
    assert profile == load(DEFAULT)  # no --calibration: the presets' default, the shipped fit
    assert trials == [draw(robot_seed(5, 0)), draw(robot_seed(5, 1))] and trials[0] != trials[1]
    assert _twin_robot(None, "datasheet", False, 5, 1) == (DATASHEET, None)
    mean, drawn = TwinRunner.build(MODEL_L, seed=5), TwinRunner.build(MODEL_L, seed=5, trial=trials[0])
    servo = mean.twin.model.actuator("servo_a").id
    assert drawn.twin.model.actuator_forcerange[servo][1] == pytest.approx(
        trials[0]["servo_torque_a"] * mean.twin.model.actuator_forcerange[servo][1])
    world = TwinRunner.build_world(MODEL_L, 2, seed=5, trials=trials)
    heavy = [r.twin.model.body_mass[r.twin.model.body(r.twin.prefix + "a").id] for r in world]
    assert heavy[0] != heavy[1]  # two robots of one world, two draws


def test_spread_is_for_the_twin_only():
    result = runner.invoke(app, ["serve", "--port", "0", "--robot", "http://127.0.0.1:9", "--spread"])
    assert result.exit_code == 2 and "a real robot (--robot) is its own" in result.output
