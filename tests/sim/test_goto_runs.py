"""`goto` in the twin (gait/goto.py, experiments/goto.py): the robot goes to a point by its own odometry and
the twin's truth says how near it ended; `flipwalker run goto` prints the runs; bad goals are one line."""

import json
import math

from typer.testing import CliRunner

from flipwalker import protocol
from flipwalker.cli import app
from flipwalker.experiments import Run
from flipwalker.experiments.goto import GOAL_M, StartFrame, run_goto
from flipwalker.experiments.harness import holds
from flipwalker.gait.goto import ARRIVED_M

runner = CliRunner()


def test_run_goto_ends_within_the_goal_in_four_of_five_physical_trials_two_metres_ahead_and_one_left():
    done = runner.invoke(app, ["run", "goto", "--x", "2000", "--y", "1000", "--seeds", "5", "--json"])
    assert done.exit_code == 0, done.output
    runs = json.loads(done.stdout)["runs"]
    assert [r["seed"] for r in runs] == [0, 1, 2, 3, 4]
    for r in runs:
        assert r["final_error_m"] == math.hypot(r["true_x_m"] - 2.0, r["true_y_m"] - 1.0)
        assert r["time_s"] > 0 and r["energy_j"] > 0
        if r["outcome"] == protocol.DONE:  # it stopped where it believed the goal was: the belief's error is
            assert r["believed_error_m"] <= ARRIVED_M  # then the odometry's, the truth's the measure
    assert holds(sum(r["arrived"] for r in runs), len(runs)), runs
    arrived = [r for r in runs if r["arrived"]]
    assert all(r["final_error_m"] <= GOAL_M and r["true_y_m"] > 0.85 for r in arrived)  # it turned left


def test_a_goal_to_the_right_and_back_is_reached_by_turning_right_on_the_stack():
    run = Run(seed=3)
    truth = StartFrame(run.twin)
    outcome = run.command({"cmd": "goto", "x": 0.2, "y": -0.7}, 60.0)
    x, y = truth.position()
    phases = [p[0] for p in run.sequencer.timeline.phases]
    assert outcome == protocol.DONE, phases
    assert any(p.startswith("turn -") for p in phases) and "stack to turn" in phases, phases
    assert math.hypot(x - 0.2, y + 0.7) <= GOAL_M, (x, y, phases)


def test_the_travel_way_drives_on_the_floor_and_stops_where_its_odometry_says():
    r = run_goto(x=1.5, y=0.0, seed=0, way="travel")
    assert r.outcome == protocol.DONE and r.flips_ok <= 2, r  # no turn needed: no flip, or the stack's pair
    assert r.believed_error_m <= ARRIVED_M and r.final_error_m <= GOAL_M, r


def test_a_goal_out_of_range_or_an_unknown_way_is_one_line_and_exit_2():
    for args in (["--x", "20000"], ["--y", "-10001"], ["--way", "hop"], ["--x", "nan"]):
        done = runner.invoke(app, ["run", "goto", *args])
        assert done.exit_code == 2, (args, done.output)
        assert "Traceback" not in done.output and len(done.output.strip().splitlines()) == 1, (args, done.output)
