"""experiments.coop and `flipwalker run coop`: two robots climb what one robot alone does not."""

import json

from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.experiments import coop

runner = CliRunner()


def test_two_robots_climb_the_frame_that_one_robot_alone_does_not():
    # the datasheet twin: the shipped profile's swept climber misses the frame (1 of 10 drawn robots: it rises
    # from a stacked top 67 mm high, not Table 1's 100; docs/calibration.md), and the report says so
    result = runner.invoke(app, ["run", "--calibration", "datasheet", "coop", "--obstacle", "frame", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    for key in ("success", "single_robot_success", "phases", "height_m", "ramp", "assistant_up", "lowest_failed"):
        assert key in data
    assert data["height_m"] == 0.1387 and data["success"] and not data["single_robot_success"]
    assert data["lowest_failed"] is None  # one robot failed the frame itself: no search
    names = [name for _, name, _, _, _ in data["phases"]]
    assert names[0] == "drive to the face" and data["phases"][-1][0] == 1  # the climber climbs last
    assert all(start <= end for _, _, start, end, _ in data["phases"])


def test_the_planner_lies_flat_where_the_step_left_is_within_eq_3_and_the_assistant_follows():
    one = coop.run_coop(MODEL_L, "stage", 0.06, seed=1)
    assert one.ramp == "flat" and one.success and one.assistant_up and one.single_robot_success
    assert [p[0] for p in one.phases] == [0, 1, 0]  # drive, climb, the assistant climbs (climb_step)
    assert one.phases[-1][1] == coop.FOLLOW and one.phases[-1][4] == "done", one.phases
    assert coop.run_coop(MODEL_L, "stage", 0.06, seed=1) == one  # deterministic for a seed


def test_bad_obstacle_or_height_gives_one_line():
    for args in (["run", "coop", "--obstacle", "wall"], ["run", "coop", "--height", "0"],
                 ["run", "coop", "--height", "400"], ["run", "coop", "--seeds", "2", "--video", "x.mp4"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1, result.output


def test_an_operator_waits_between_the_crews_commands_and_the_time_says_so():
    result = runner.invoke(app, ["run", "--nominal", "--operator", "1", "coop", "--obstacle", "frame", "--json"])
    assert result.exit_code == 0, result.output
    timed = json.loads(result.output)
    own = json.loads(runner.invoke(app, ["run", "--nominal", "coop", "--obstacle", "frame", "--json"]).output)
    assert own["operator_seconds"] == 0.0 and timed["success"] and own["success"]
    waits = timed["operator_seconds"]
    assert waits >= 3.0 and waits == int(waits)  # a whole 1 s before each command after the first
    assert timed["sim_seconds"] > own["sim_seconds"] + 0.8 * waits
    said = runner.invoke(app, ["run", "--nominal", "--operator", "1", "coop", "--obstacle", "frame"]).output
    assert f"(the operator's waits {waits:.1f} s of it)" in said
