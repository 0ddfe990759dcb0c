"""`flipwalker model export`, `run flat` and `run climb`: files, figures, and one-line errors."""

import json

import mujoco
from typer.testing import CliRunner

from flipwalker.cli import app

runner = CliRunner()


def test_export_writes_a_scene_the_viewer_can_open_as_menagerie_would_ship_it(tmp_path):
    result = runner.invoke(app, ["model", "export", "--model", "S", "--out", str(tmp_path / "m")])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["CHANGELOG.md", "LICENSE", "README.md",
                                                                "flipwalker.png", "flipwalker.xml", "scene.xml"]
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "m" / "scene.xml"))
    assert model.nu == 4
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)  # what the viewer's "Load key" does
    start = data.qpos.copy()
    mujoco.mj_step(model, data, 200)  # 1 s at rest: home is a pose the robot lies still in
    assert abs(data.qpos[:3] - start[:3]).max() < 2e-3 and sum(w.number for w in data.warning) == 0
    robot = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]  # the terrain's geoms hang off world
    visual = [g for g in robot if model.geom_group[g] == 2]
    collision = [g for g in robot if model.geom_group[g] == 3]
    assert len(visual) > len(collision) > 0 and len(visual) + len(collision) == len(robot)  # the look, the physics
    assert all(model.geom_contype[g] == model.geom_conaffinity[g] == 0 for g in visual)
    assert all(model.geom_contype[g] or model.geom_conaffinity[g] for g in collision)
    readme = (tmp_path / "m" / "README.md").read_text()
    assert "flipwalker run flat --view" in readme and "rear pair" in readme and "`home`" in readme


def test_the_export_passes_menagerie_s_folder_checks_and_names_the_mujoco_it_needs(tmp_path):
    import tomllib
    from pathlib import Path

    import imageio.v3 as iio

    out = tmp_path / "flipwalker_l"
    assert runner.invoke(app, ["model", "export", "--out", str(out)]).exit_code == 0
    # model_dir_test.py: README.md, LICENSE (exactly that name), CHANGELOG.md, a scene*.xml
    assert all((out / name).is_file() for name in ("README.md", "LICENSE", "CHANGELOG.md")) and any(out.glob("scene*.xml"))
    root = Path(__file__).resolve().parents[2]
    assert (out / "LICENSE").read_text() == (root / "LICENSE").read_text()
    sim = tomllib.loads((root / "pyproject.toml").read_text())["project"]["optional-dependencies"]["sim"]
    floor = next(d for d in sim if d.startswith("mujoco>=")).split(">=")[1]
    readme = (out / "README.md").read_text()
    assert f"Requires MuJoCo {floor} or later" in readme and f"with MuJoCo {mujoco.__version__}" in readme
    image = iio.imread(out / "flipwalker.png")
    assert image.shape == (480, 640, 3)
    shell = image[..., 2].astype(int) - image[..., 0] > 6  # the blue-grey shell; the floor's greys lean yellow
    assert 0.02 < shell.mean() < 0.5  # the robot is in the picture, not the floor alone


def test_an_export_that_cannot_render_says_so_in_one_line_and_writes_nothing(tmp_path):
    import subprocess
    import sys

    env = dict(__import__("os").environ, MUJOCO_GL="bogus")
    done = subprocess.run([sys.executable, "-m", "flipwalker", "model", "export", "--out", str(tmp_path / "m")],
                          capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().startswith("error: cannot render the preview") and "MUJOCO_GL" in done.stderr
    assert not (tmp_path / "m").exists()


def test_run_flat_prints_the_figures_as_json():
    result = runner.invoke(app, ["run", "flat", "--cycles", "1", "--json", "--seed", "2"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    for key in ("speed_bl_per_s", "advance_per_cycle_m", "flips_ok", "flips_failed", "cost_of_transport",
                "energy_j", "sim_seconds", "wall_seconds"):
        assert key in data
    assert data["flips_ok"] == 4 and data["flips_failed"] == 0
    import mujoco
    import numpy

    from flipwalker import __version__
    assert data["versions"] == {"flipwalker": __version__, "mujoco": mujoco.__version__, "numpy": numpy.__version__}


def test_bad_options_give_one_line_and_exit_code_2(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)  # --view without a desktop is an error too
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    for args in (["run", "flat", "--mode", "walk"], ["run", "flat", "--model", "X"],
                 ["run", "flat", "--cycles", "0"], ["model", "export", "--terrain", "lava"],
                 ["run", "flat", "--video", "out.avi"], ["run", "flat", "--view"],
                 ["run", "climb", "--drop", "-5"], ["run", "climb", "--drop", "400"], ["run", "climb", "--model", "Q"],
                 ["run", "step", "--height", "0"], ["run", "step", "--approach", "-1"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert "Traceback" not in result.output
        assert len(result.output.strip().splitlines()) == 1, result.output


def test_run_cot_reports_the_prediction_beside_the_paper():
    result = runner.invoke(app, ["run", "--nominal", "cot", "--json"])  # the mean robot: a drawn one may
    # curve its drive enough to make driving the costlier
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["flip"]["paper_cot"] == 16.98 and data["drive"]["paper_cot"] == 3.27
    for mode in ("flip", "drive"):
        r = data[mode]
        assert r["outcome"] == "done" and r["distance_m"] >= 2.5
        assert r["twin_cot"] > 0 and r["gap"] == r["twin_cot"] / r["paper_cot"] - 1
    # flipping costs more than driving, as the paper measured it: teleoperated (the twin's own flip-walk, 3x
    # faster than the paper's and no operator between flips, now costs a little less than its drive)
    assert data["operated"]["twin_cot"] > data["drive"]["twin_cot"]


def test_run_climb_from_one_ledge_prints_the_measured_h_as_json():
    result = runner.invoke(app, ["run", "climb", "--drop", "30", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["climbed"] and data["outcome"] == "done"
    assert 0.030 < data["climb_height_m"] < 0.050  # the ledge plus the hinge's height above the deck
    assert data["model_h_m"] > 0.07 and data["trial_h_m"] == 0.078


def test_run_step_walks_onto_a_low_step_and_says_so_as_json():
    result = runner.invoke(app, ["run", "--nominal", "step", "--height", "30", "--plain", "--json"])  # the mean
    # robot: drawn ones climb 30 mm in 8 of 10 trials (seeds 0-9), with either flip timing
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["climbed"] and data["height_m"] == 0.03 and data["approach_m"] == 0.08


def test_every_run_takes_the_design_options_and_carries_the_segment_length():
    # the variant of the issue walks the same way; a custom segment shows in the JSON of every run
    walk = runner.invoke(app, ["run", "flat", "--leg", "165", "--offset", "25", "--cycles", "1", "--json"])
    assert walk.exit_code == 0, walk.output
    data = json.loads(walk.output)
    assert data["model"] == "custom (from L)" and data["segment_length_m"] == 0.25 and data["flips_failed"] == 0
    assert 0.45 < data["advance_per_cycle_m"] < 0.55  # two 250 mm segments
    climb = runner.invoke(app, ["run", "climb", "--segment", "240", "--drop", "30", "--json"])
    assert climb.exit_code == 0, climb.output
    assert json.loads(climb.output)["segment_length_m"] == 0.24
    step = runner.invoke(app, ["run", "step", "--model", "S", "--terrain", "grass", "--height", "30", "--json"])
    assert step.exit_code in (0, 1), step.output  # 1: it did not climb (on grass Model S falls back)
    assert json.loads(step.output)["segment_length_m"] == 0.22


def test_a_design_or_terrain_the_run_cannot_build_is_one_line_naming_the_option():
    for args, named in ((["run", "flat", "--leg", "240"], "--leg 240 mm"),
                        (["run", "cot", "--segment", "-1"], "--segment -1 mm"),
                        (["run", "flat", "--terrain", "lava"], "--terrain 'lava'"),
                        (["run", "climb", "--terrain", "rocks"], "--terrain 'rocks'")):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert len(result.output.strip().splitlines()) == 1 and named in result.output, result.output


def test_run_flat_over_seeds_prints_the_spread():
    result = runner.invoke(app, ["run", "flat", "--model", "S", "--seeds", "3", "--cycles", "1", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert [r["seed"] for r in data["runs"]] == [0, 1, 2]
    summary = data["summary"]
    assert summary["runs"] == 3 and summary["done"] == sum(r["outcome"] == "done" for r in data["runs"])
    low, high = summary["advance_per_cycle_m"]
    assert low == min(r["advance_per_cycle_m"] for r in data["runs"]) and low <= high
    text = runner.invoke(app, ["run", "flat", "--seeds", "2", "--cycles", "1"])
    assert text.exit_code == 0 and "seeds 0-1: 2 of 2 done" in text.output, text.output
    both = runner.invoke(app, ["run", "flat", "--seeds", "2", "--video", "x.mp4"])
    assert both.exit_code == 2 and len(both.output.strip().splitlines()) == 1


def test_one_climb_or_step_that_fails_exits_1_after_saying_so():
    high = runner.invoke(app, ["run", "step", "--height", "150"])
    assert high.exit_code == 1 and "did not climb" in high.output
    ledge = runner.invoke(app, ["run", "climb", "--drop", "140", "--json"])
    assert ledge.exit_code == 1 and json.loads(ledge.output)["climbed"] is False
    low = runner.invoke(app, ["run", "step", "--height", "30"])
    assert low.exit_code == 0 and "climbed" in low.output
