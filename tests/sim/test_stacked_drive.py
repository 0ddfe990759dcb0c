"""Driving stacked (issue 23, docs/stacked-driving.md): the `stack` command puts b on the wheeled segment a,
and the drive then carries it, where the paper's flat drive drags it behind."""

import json

from typer.testing import CliRunner

from flipwalker import protocol
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.experiments.drive import carried, hold, run_drive
from flipwalker.experiments.harness import STEP, Run


def test_the_stack_puts_b_on_the_wheels_and_the_drive_carries_it_faster_and_cheaper_than_dragging_it():
    for design in (MODEL_L, MODEL_S):
        seen = []
        stacked = run_drive(design, seed=0, stacked=True,
                            watch=lambda run: seen.append((run.sequencer.estimator.face, carried(run.twin))) and None)
        flat = run_drive(design, seed=0)
        assert stacked.outcome == flat.outcome == protocol.DONE, (stacked.outcome, flat.outcome)
        assert stacked.distance_m >= 2.5 and stacked.flips_ok == 1 and stacked.flips_failed == 0
        assert len(seen) > 100 and all(face == {"a": "up", "b": "down"} and truth for face, truth in seen), design.name
        assert stacked.speed_m_per_s > flat.speed_m_per_s, design.name
        assert stacked.cost_of_transport < flat.cost_of_transport, design.name


def test_with_the_wheels_on_top_the_drive_spins_them_in_the_air_and_the_robot_stays_where_it_is():
    run = Run(MODEL_L, "floor", 0, operator=0.0)
    for _ in range(3):  # flat, a leading -> b on a -> flat, b leading -> a on b
        assert run.command(STEP, 20.0) == protocol.DONE
    assert run.settle() and (run.sequencer.config["pose"], run.sequencer.config["top"]) == ("stacked", "a")
    x0, t0 = run.twin.centroid(), run.twin.now()
    assert hold(run, 1.0, 1.0, lambda: run.twin.now() - t0 >= 2.0, 5.0) == protocol.DONE
    assert abs(run.twin.centroid()[0] - x0[0]) < 0.005 and abs(run.twin.centroid()[1] - x0[1]) < 0.005


def test_run_drive_stacked_and_run_flat_mode_drive_stacked_print_the_drive_s_json():
    runner = CliRunner()
    out = runner.invoke(app, ["run", "drive_stacked", "--model", "S", "--distance", "500", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    drive = json.loads(runner.invoke(app, ["run", "drive", "--model", "S", "--distance", "500", "--json"]).output)
    assert data["experiment"] == "drive_stacked" and data["options"] == drive["options"]
    assert data["runs"][0].keys() == drive["runs"][0].keys() and data["runs"][0]["outcome"] == protocol.DONE
    assert data["runs"][0]["speed_m_per_s"] > drive["runs"][0]["speed_m_per_s"]
    flat = runner.invoke(app, ["run", "flat", "--mode", "drive_stacked", "--distance", "500", "--json"])
    assert flat.exit_code == 0, flat.output
    flat = json.loads(flat.output)
    assert flat["mode"] == "drive_stacked" and flat["outcome"] == protocol.DONE and flat["distance_m"] >= 0.5
    bad = runner.invoke(app, ["run", "flat", "--mode", "stacked"])
    assert bad.exit_code == 2 and "drive_stacked" in bad.output and "Traceback" not in bad.output
