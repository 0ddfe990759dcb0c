"""`run climb | step | gap` record one run with --video and count tries over --seeds; `run cot --seeds`;
the stage `serve --terrain stage` sets up."""

import functools
import json
import re

import imageio.v3 as iio
import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, MODEL_S

runner = CliRunner()


@pytest.fixture
def few_frames(monkeypatch):
    """The chase camera at 2 frames a second: the same camera and encoder, fewer of its slow software-GL frames."""
    from flipwalker.sim import views

    monkeypatch.setattr(views, "ChaseVideo", functools.partial(views.ChaseVideo, fps=2))


@pytest.mark.parametrize("args", [["climb", "--drop", "30"], ["step", "--height", "30"],  # (one seed's approach)
                                  ["gap", "--width", "100"]])
def test_video_records_the_one_run(args, tmp_path, few_frames):
    out = tmp_path / "run.mp4"
    result = runner.invoke(app, ["run", *args, "--video", str(out), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)  # the bar stays off with --json: only the JSON is printed
    assert out.read_bytes()[4:8] == b"ftyp"  # an MP4
    run = data if "sim_seconds" in data else (data.get("tries") or data["runs"])[0]
    assert len(data.get("tries") or data.get("runs") or [run]) == 1
    seconds = run["sim_seconds"]
    frames = list(iio.imiter(out))
    assert len(frames) >= int(2 * seconds) and frames[-1].std() > 1.0  # the whole run, not a blank frame


@pytest.mark.parametrize("args", [["climb", "--drop", "30", "--seeds", "2"], ["climb"], ["gap"],
                                  ["step", "--height", "30", "--seeds", "2"], ["step", "--plain"],
                                  ["gap", "--width", "100", "--seeds", "2"]])
def test_video_of_more_than_one_run_is_one_line(args, tmp_path):
    result = runner.invoke(app, ["run", *args, "--video", str(tmp_path / "x.mp4")])
    assert result.exit_code == 2 and "--video: record one run at a time" in result.output, result.output
    assert len(result.output.strip().splitlines()) == 1 and not (tmp_path / "x.mp4").exists()


def test_a_climb_over_seeds_counts_the_tries():
    result = runner.invoke(app, ["run", "climb", "--drop", "30", "--seed", "3", "--seeds", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["seeds"] == [3, 4] and [t["drop_m"] for t in data["tries"]] == [0.03, 0.03]
    assert data["successes"] == sum(t["climbed"] for t in data["tries"]) == 2 and data["climbed"]
    assert data["model_h_m"] > 0.07  # eq. (3) beside it, as for one climb
    high = runner.invoke(app, ["run", "climb", "--drop", "140", "--seeds", "2"])
    assert high.exit_code == 1 and "did not climb in 0 of 2 tries (0-66 % at 95 %)" in high.output, high.output
    search = runner.invoke(app, ["run", "climb", "--seeds", "2"])
    assert search.exit_code == 2 and "the search runs at one seed" in search.output


def test_frame_hook_sees_every_tick_and_changes_nothing():
    from flipwalker.experiments import run_climb, run_gap, run_step
    from flipwalker.gait import GAIT_DT

    for run in (lambda hook: run_climb(MODEL_L, 0.03, 1, frame_hook=hook),
                lambda hook: run_step(MODEL_L, 0.03, 0.0, 1, maneuver=True, frame_hook=hook),
                lambda hook: run_gap(MODEL_L, 0.1, 1, frame_hook=hook)):
        ticks = []
        seen = run(lambda twin: ticks.append(twin.now()))
        assert seen == run(None)  # bit for bit
        assert abs(len(ticks) * GAIT_DT - seen.sim_seconds) < 1.5 * GAIT_DT  # the push and the maneuver too


def test_cot_over_seeds_gives_the_mean_and_spread():
    result = runner.invoke(app, ["run", "cot", "--seeds", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    for mode in ("flip", "drive"):
        cots = [r[mode]["twin_cot"] for r in data["runs"]]
        s = data["summary"][mode]
        assert s["runs"] == 2 and s["done"] == 2 and s["twin_cot"] == [min(cots), max(cots)]
        assert s["mean_twin_cot"] == pytest.approx(sum(cots) / 2) and s["paper_cot"] == data["runs"][0][mode]["paper_cot"]
    text = runner.invoke(app, ["run", "cot", "--seeds", "2"])
    assert "flip: 2 of 2 done (34-100 % at 95 %); CoT" in text.output and "the paper's 16.98" in text.output, text.output
    assert "fig5: 2 of 2 done" in text.output and "BL/s, the paper's —" in text.output  # no pace in the paper


def test_serve_terrain_stage_is_the_papers_80_mm_stage_ahead_of_the_robot():
    from flipwalker import paper, protocol
    from flipwalker.experiments import Run
    from flipwalker.server.runner import TwinRunner
    from flipwalker.sim.terrain import START_FRONT

    twin = TwinRunner.build(MODEL_L, terrain="stage").twin  # what `serve --terrain stage` runs
    stage = twin.model.geom("step")
    assert stage.pos[0] - stage.size[0] == pytest.approx(START_FRONT) and 2 * stage.size[2] == pytest.approx(0.08)
    assert stage.size[0] * 2 > 1.0  # a long top
    assert twin.segment_pose("a")[0][0] + MODEL_L.segment_length / 2 < START_FRONT  # on the floor behind it
    run = Run(MODEL_L, "stage")
    assert run.command({"cmd": "climb_step", "max_distance": 1.0}, 60.0) == protocol.DONE
    assert all(run.twin.segment_pose(s)[0][2] > paper.STAGE.si for s in "ab")  # Model L climbs it alone
    frame = TwinRunner.build(MODEL_L, terrain="coop_frame").twin.model.geom("beam0")
    assert 2 * frame.size[2] == pytest.approx(paper.FRAME.si, abs=2e-4)  # (the MJCF's 0.1 mm)
    assert frame.pos[0] - frame.size[0] == pytest.approx(START_FRONT)


def test_the_climb_search_says_what_h_is_and_shows_every_ledge_tried():
    result = runner.invoke(app, ["run", "climb", "--model", "S"])
    assert result.exit_code == 0, result.output
    found, what, scan = result.stdout.splitlines()[:3]
    h_ok, drop_ok, h_failed, drop_failed = map(float, re.search(
        r"h = ([\d.]+) mm from a ([\d.]+) mm ledge and fails at ([\d.]+) mm from a ([\d.]+) mm ledge", found).groups())
    half = (MODEL_S.r + MODEL_S.R) / 2 * 1e3  # a segment is r + R thick; its hinge centre sits at half that
    assert f"the ledge plus half a segment's thickness ({half:.1f} mm)" in what
    assert h_ok == pytest.approx(drop_ok + half, abs=1.0) and h_failed == pytest.approx(drop_failed + half, abs=1.0)
    upright = float(re.search(r"passed upright the hinge stood at ([\d.]+) mm", what).group(1))
    assert upright < h_ok  # the third reading of h_trial: the deck segment tilts back under the push
    tried = scan.split("): ", 1)[1].split(", ")
    assert tried[:2] == ["0.0 mm 16.3 mm", "10.0 mm 26.0 mm"] and f"{drop_failed:.1f} mm failed" in tried


def test_a_search_that_finds_nothing_says_so_in_one_line_and_exits_1():
    from flipwalker.sim.terrain import Ledge

    weak = ["run", "climb", "--servo-torque", "0.1"]  # a servo that lifts no segment off any ledge
    said = CliRunner().invoke(app, weak)
    assert said.exit_code == 1 and said.output.strip().splitlines() == [
        "nothing found: no ledge from 0 mm up was climbed"], said.output
    as_json = CliRunner().invoke(app, weak + ["--json"])
    assert as_json.exit_code == 1, as_json.output
    data = json.loads(as_json.output)
    assert data["climb_height_m"] is None and data["scan"][0]["drop_m"] == 0.0
    assert len(data["scan"]) == round(Ledge.MAX_DROP / 0.01) + 1 and not any(r["climbed"] for r in data["scan"])


def test_the_step_searchs_every_height_is_a_rate_with_its_interval():
    from flipwalker.cli.obstacles import _step_line

    data = {"seeds": [0, 1, 2, 3, 4], "lower_failures": [], "height_m": 0.09, "successes": 4, "failed_height_m": 0.1,
            "failed_successes": 1, "tries": [{"runs": [{}] * 5}] * 2,
            "scan": [{"height_m": 0.09, "climbed": True, "successes": 4},
                     {"height_m": 0.1, "climbed": False, "successes": 1}]}
    found, scan = _step_line("L", data, None, None).splitlines()
    assert "from 4 of 5 random approaches (38-96 % at 95 %)" in found and "10 runs" in found
    assert scan == "  tried, steps (climbed from, at 95 %): 90.0 mm 4 of 5 (38-96 %), 100.0 mm 1 of 5 (4-62 %)"
