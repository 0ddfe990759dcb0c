"""calibrate --fit: a fit declares the targets that steer it before it runs, every other is held out; the
workers measure only those, the profile records the roles, and the report reads them back."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker import calibration
from flipwalker.calibration.fit import CalibrationError
from flipwalker.cli import app
from flipwalker.experiments.targets import FIT, TARGETS, loss, wanted
from flipwalker.report import calibration as columns

runner = CliRunner()
LEDGES = ("climb_s_ledge_m", "climb_l_ledge_m")


def test_a_declared_fit_steers_by_its_targets_and_holds_out_the_rest():
    goal = calibration.goals("paper", LEDGES)
    assert goal.fitted() == ["climb_l_ledge_m", "climb_s_ledge_m"]  # in the targets' order
    assert goal.row("climb_l_m", 0.078)["role"] == "held-out" and goal.row("climb_s_ledge_m", 0.04)["role"] == "fit"
    assert {p.inputs["role"] for p in goal.points([{"leg_friction": 0.8}], 0)} == {"climb_l_ledge_m+climb_s_ledge_m"}
    paper = {t.name: t.paper for t in TARGETS}
    value, measured, _ = goal.score({**paper, "climb_s_ledge_m": 0.0425 * 1.15, "drive_l_bl_s": 2.0})
    assert measured == {"climb_l_ledge_m": 0.078, "climb_s_ledge_m": pytest.approx(0.0425 * 1.15)}
    assert value == pytest.approx(1.0)  # 15 % off a 15 % tolerance; the drive, 110 % off, is held out now
    assert goal.groups() == {"climb": ["climb_l_ledge_m", "climb_s_ledge_m"]}
    default = calibration.goals("paper")
    assert default.declared is None and default.fitted() == list(FIT)
    assert {p.inputs["role"] for p in default.points([{}], 0)} == {"fit"}  # the sweep keys of every fit before


@pytest.mark.parametrize("fit, message", [(("speed",), "--fit: unknown target speed"),
                                          (("gap_crossed",), "an outcome is checked over drawn robots")])
def test_a_declared_fit_names_known_figures_only(fit, message, tmp_path):
    with pytest.raises(CalibrationError, match=message):
        calibration.goals("paper", fit)
    result = runner.invoke(app, ["calibrate", "--fit", ",".join(fit), "--out", str(tmp_path / "p.json")])
    assert result.exit_code == 2 and message in result.output and "Traceback" not in result.output


def test_a_declared_target_needs_a_goal_and_a_recording_declares_none(tmp_path):
    to = tmp_path / "to.json"
    to.write_text(json.dumps({"targets": {"drive_l_bl_s": 0.95}}))
    with pytest.raises(CalibrationError, match="no goal for climb_s_m in --to"):
        calibration.goals(str(to), ("climb_s_m",))
    assert calibration.goals(str(to), ("drive_l_bl_s",)).fitted() == ["drive_l_bl_s"]
    with pytest.raises(CalibrationError, match="only with --to paper"):
        calibration.goals(str(tmp_path / "run.mcap"), ("climb_s_m",))
    result = runner.invoke(app, ["calibrate", "--fit", " , ", "--out", str(tmp_path / "p.json")])
    assert result.exit_code == 2 and "--fit: name at least one target" in result.output


def test_a_role_of_target_names_measures_those_and_nothing_else():
    assert wanted("climb_s_m+cot_drive") == ("climb_s_m", "cot_drive") and "climb_between" in wanted("held-out")
    with pytest.raises(ValueError, match=r"unknown: 'warp'"):
        wanted("climb_s_m+warp")
    said = runner.invoke(app, ["run", "--nominal", "paper_targets", "--role", "climb_s_m+warp"])
    assert said.exit_code == 2 and "unknown: 'warp'" in said.output and "Traceback" not in said.output


def test_a_declared_fit_writes_its_roles_and_the_report_reads_them(tmp_path):
    out = tmp_path / "s.json"
    result = runner.invoke(app, ["calibrate", "--fit", "climb_s_ledge_m", "--factors", "leg_friction", "--trials", "1",
                                 "--check-seeds", "0", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    written = json.loads(out.read_text())
    assert {k: v["role"] for k, v in written["targets"].items()} == {"climb_s_ledge_m": "fit"}
    assert written["targets"]["climb_s_ledge_m"]["measured"] > 0.02  # S climbed: one search, nothing else run
    assert columns.steered(str(out)) == ("climb_s_ledge_m",)
    # the shipped `paper` steered by the default set and, since its tip's stage declared it, Model S's climb
    assert columns.steered("paper") == tuple(t.name for t in TARGETS if t.name in FIT or t.name == "climb_s_m")
    paper = {t.name: t.paper for t in TARGETS}
    off = {**paper, "climb_s_ledge_m": 0.0425 * 1.3, "cot_drive": 9.0}
    s = columns.section(str(out), {"datasheet": off, "calibrated": paper}, fit=columns.steered(str(out)))
    roles = {r["target"]: r["role"] for r in s["rows"]}
    assert roles["climb_s_ledge_m"] == "fit" and roles["cot_drive"] == roles["climb_l_m"] == "held-out"
    assert s["loss"]["datasheet"] == pytest.approx(4.0) == loss(off, fit=("climb_s_ledge_m",))
