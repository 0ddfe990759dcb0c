"""The firmware bundle walks the twin through its own HTTP API: as far as the twin's own gait walks it,
the same in lockstep every time, on Model L and S; and the command line that runs it."""

import io
import json

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.experiments.harness import Conditions, under
from flipwalker.experiments.walk import run_flip
from flipwalker.sitl.session import Session


def _walk(design, cycles, seed=0):
    with Session(design, seed=seed, lockstep=True) as session:
        return session.walk(cycles, serial=io.StringIO())


@pytest.fixture(scope="module")
def walked():
    return _walk(MODEL_L, 2)


def test_the_firmware_walks_model_l_as_far_as_the_twins_own_gait(walked):
    with under(Conditions(spread=True)):  # run flat's default: the seed draws the robot
        twin = run_flip(MODEL_L, cycles=2, seed=0).as_dict()
    assert (walked["flips_ok"], walked["flips_failed"], walked["outcome"]) == (8, 0, "done")
    assert walked["trial"] == twin["trial"]  # the same drawn robot
    assert abs(walked["advance_per_cycle_m"] / twin["advance_per_cycle_m"] - 1) < 0.05
    assert set(twin) <= set(walked)
    board = walked["sitl"]
    assert board["boots"] == 1 and board["longest_feed_gap_s"] <= 0.02 + 1e-9  # the loop fed the WDT each tick
    assert board["watchdog_feeds"] >= walked["sim_seconds"] * 50 - 1


def test_two_lockstep_walks_give_the_same_result(walked):
    again = _walk(MODEL_L, 2)
    assert {k: v for k, v in again.items() if k != "wall_seconds"} == \
        {k: v for k, v in walked.items() if k != "wall_seconds"}


def test_the_firmware_walks_model_s_a_cycle():
    result = _walk(MODEL_S, 1)
    assert (result["flips_ok"], result["flips_failed"], result["outcome"]) == (4, 0, "done")
    assert result["advance_per_cycle_m"] > 1.5 * MODEL_S.segment_length


def test_sitl_on_the_command_line_prints_run_flats_json_and_refuses_bad_input_in_one_line():
    runner = CliRunner()
    out = runner.invoke(app, ["sitl", "--model", "S", "--walk", "1", "--lockstep", "--json", "--quiet"])
    assert out.exit_code == 0, out.output
    result = json.loads(out.stdout)
    assert result["model"] == "S" and result["flips_ok"] == 4 and "versions" in result
    bad = runner.invoke(app, ["sitl", "--json"])
    assert bad.exit_code == 2
    assert "--walk" in bad.output and "Traceback" not in bad.output
