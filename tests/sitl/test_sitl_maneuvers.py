"""A maneuver through the firmware's HTTP API on its experiment's ground: as the twin's own experiment does
it (the same keys, the same outcome, about the same time); and the command line's refusals."""

import io

from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.experiments.gap import run_gap
from flipwalker.experiments.harness import Conditions, under
from flipwalker.sitl.maneuvers import world
from flipwalker.sitl.session import Session


def test_the_firmware_crosses_the_papers_gap_as_the_twins_own_maneuver_does():
    with Session(MODEL_L, world("cross_gap", MODEL_L, "floor"), seed=0, lockstep=True) as session:
        board = session.maneuver("cross_gap", serial=io.StringIO())
    with under(Conditions(spread=True)):  # the seed draws the robot, as the session's
        twin = run_gap(MODEL_L, seed=0).as_dict()
    assert set(twin) <= set(board)
    assert (board["crossed"], board["outcome"], board["flips_failed"]) == (True, "done", 0), board
    assert (board["width_m"], board["placement_m"]) == (twin["width_m"], twin["placement_m"])
    assert board["flips_ok"] == twin["flips_ok"]
    assert abs(board["sim_seconds"] / twin["sim_seconds"] - 1) < 0.1
    assert [p[0] for p in board["phases"]] == [p[0] for p in twin["phases"]]  # the same parts, in order
    assert board["sitl"]["boots"] == 1 and board["sitl"]["longest_feed_gap_s"] <= 0.02 + 1e-9


def test_sitl_refuses_a_maneuver_it_has_not_or_on_a_ground_it_does_not_run_on_in_one_line():
    runner = CliRunner()
    for args, says in ((["--maneuver", "jump"], "cross_gap"), (["--maneuver", "cross_gap", "--terrain", "grass"],
                                                               "floor"), (["--maneuver", "travel", "--walk", "1"],
                                                                          "one of them")):
        out = runner.invoke(app, ["sitl", *args, "--json"])
        assert out.exit_code == 2 and says in out.output and "Traceback" not in out.output, out.output
