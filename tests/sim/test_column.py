"""A column of three robots (issue 22): each follower keeps its spacing behind the robot ahead from the
poses the robots radio, never the twin's truth, and the truth finds them apart and past the end. Each seed
draws its robots (sim.trials), as `flipwalker run column` does."""

import math

from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.experiments.column import MAX_ROBOTS
from flipwalker.experiments.column import run_column as _run_column
from flipwalker.experiments.harness import Conditions, under
from flipwalker.gait.column import STEP, STOP, WAIT, Follower, in_column
from flipwalker.sim import physics

SPACING = 0.15  # m each follower keeps
GAP = 0.1  # m: no two neighbours come closer than this (the odometry drifts a few cm on the floor)
SETTINGS = {"cycle_advance": 0.5}


def run_column(**options):
    """A physical trial: the seed draws each robot."""
    with under(Conditions(spread=True)):
        return _run_column(**options)


def test_the_rule_steps_only_while_the_step_leaves_the_spacing_clear():
    follower = Follower((-1.0, 0.0, 0.0), 2.0, SPACING, 0.25, SETTINGS)
    here = {"x": 0.0, "y": 0.0, "yaw": 0.0}  # its middle at x = -1 m: its front end at -0.75
    clear = -1.0 + 0.5 + 0.125 + SPACING  # the ahead's middle where one step leaves exactly the spacing
    assert follower.next(here, {"x": clear + 0.01}) == STEP
    assert follower.next(here, {"x": clear - 0.01}) == WAIT
    assert follower.next(here) == STEP  # a leader: nobody ahead
    assert follower.next({"x": 3.3, "y": 0.0, "yaw": 0.0}) == STOP  # its rear end past its line
    turned = in_column((1.0, 2.0, math.pi / 2), {"x": 1.0, "y": 0.0, "yaw": 0.0})
    assert abs(turned["x"] - 1.0) < 1e-9 and abs(turned["y"] - 3.0) < 1e-9


def test_three_robots_follow_to_the_end_and_never_close_in():
    r = run_column(robots=3, spacing=SPACING, seed=0, terrain="floor", end=0.3)
    assert r.reached == 3 and r.outcome == "done", r.outcome
    assert all(f > 0 for f in r.flips_ok_each) and r.flips_failed == 0
    assert r.touching_ticks == 0 and r.closest_approach_m >= GAP, r.closest_approach_m
    assert r.states == [STOP] * 3


def test_the_followers_act_on_what_they_hear_not_on_the_truth():
    """The leader's radio stuck on its first message: the truth's leader walks away, the followers wait."""
    first = []

    def stuck(sent):
        first[:] = first or sent[:1]
        return first + sent[1:]

    r = run_column(robots=3, spacing=SPACING, seed=0, terrain="floor", end=0.3, radio=stuck)
    assert r.reached_each[0] and r.flips_ok_each[0] > 10
    assert r.flips_ok_each[1:] == [0, 0] and r.states[1:] == [WAIT, WAIT]


def test_the_robots_option_is_bounded_by_the_world():
    assert MAX_ROBOTS == physics.MAX_ROBOTS
    result = CliRunner().invoke(app, ["run", "column", "--robots", str(MAX_ROBOTS + 1)])
    assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1, result.output
