"""flipwalker calibrate: the loss, the goals it reads, a fit that recovers a hidden factor (identifiability),
a study that resumes, and bad input in one line."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker import calibration
from flipwalker.calibration.fit import CalibrationError, fitted_robots, pooled
from flipwalker.cli import app
from flipwalker.experiments.targets import TARGET, TARGETS, loss
from flipwalker.sim import model
from flipwalker.sim.profile import load as calibration_profile

runner = CliRunner()


def test_the_loss_counts_each_fit_target_in_its_tolerances_and_nothing_held_out():
    goals = {t.name: t.paper for t in TARGETS}
    assert loss(goals) == 0.0
    off = {**goals, "drive_l_bl_s": goals["drive_l_bl_s"] * 1.10, "climb_s_m": 1.0, "stage_alone": 1.0}
    assert loss(off) == pytest.approx(1.0)  # 10 % off a 10 % tolerance; held-out ones do not count
    assert loss({**goals, "cot_drive": None}) == 100.0  # a run that failed outright
    assert TARGET["stage_alone"].met(0.0) and not TARGET["stage_alone"].met(1.0)
    assert TARGET["climb_l_m"].met(0.078 * 1.14) and not TARGET["climb_l_m"].met(0.078 * 1.16)


@pytest.mark.parametrize("text, message", [(None, "no such file"), ("{", "not JSON"), ("{}", "no \"targets\""),
                                           ('{"targets": {"speed": 1}}', "unknown target speed"),
                                           ('{"targets": {"gap_crossed": 1}}', "names no fit target"),
                                           ('{"targets": {"cot_drive": -3}}', "must be positive")])
def test_goals_from_a_file_are_checked(tmp_path, text, message):
    path = tmp_path / "to.json"
    if text is not None:
        path.write_text(text)
    with pytest.raises(CalibrationError, match=message):
        calibration.goals(str(path))
    result = runner.invoke(app, ["calibrate", "--to", str(path), "--out", str(tmp_path / "p.json")])
    assert result.exit_code == 2 and message in result.output and "Traceback" not in result.output


def test_a_fit_recovers_a_hidden_factor_from_a_twins_measurements(tmp_path):
    """Identifiability: measurements of a twin with hidden motors (wheel torque 0.7) give back 0.7 within
    10 %, and the fit says how tightly the data pins it (its spread among the near-best fits)."""
    recorded = runner.invoke(app, ["run", "--nominal", "paper_targets", "--wheel-torque", "0.7", "--json"])
    assert recorded.exit_code == 0, recorded.output
    to = tmp_path / "twin.json"
    to.write_text(recorded.output)
    measured = json.loads(recorded.output)["runs"][0]
    out, study = tmp_path / "fitted.json", tmp_path / "study.log"
    args = ["calibrate", "--to", str(to), "--factors", "wheel_torque", "--trials", "10", "--workers", "2",
            "--check-seeds", "0", "--study", str(study), "--out", str(out), "--json"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    profile = json.loads(out.read_text())
    assert profile["factors"]["wheel_torque"] == pytest.approx(0.7, rel=0.10)
    assert profile["free"] == ["wheel_torque"] and profile["factors"]["servo_speed"] == 1.0
    assert profile["loss"] < profile["datasheet_loss"] and profile["trials"] == 10
    low, high = profile["spread"]["wheel_torque"]
    assert low <= profile["factors"]["wheel_torque"] <= high and high - low < 0.2
    assert (tmp_path / "fitted.png").stat().st_size > 1000
    again = runner.invoke(app, args[:6] + ["12"] + args[7:])  # the study resumes: two more trials, not twelve
    assert again.exit_code == 0, again.output
    assert json.loads(out.read_text())["trials"] == 12
    other = runner.invoke(app, ["calibrate", "--factors", "wheel_speed", "--trials", "1", "--study", str(study),
                                "--out", str(out)])
    assert other.exit_code == 2 and "fitted other goals or factors" in other.output
    run = runner.invoke(app, ["run", "--nominal", "--calibration", str(out), "flat", "--mode", "drive", "--distance",
                              "2500", "--json"])
    assert run.exit_code == 0 and json.loads(run.output)["speed_bl_per_s"] == pytest.approx(
        measured["drive_l_bl_s"], rel=TARGET["drive_l_bl_s"].tolerance)  # drives as the hidden one did


def test_pooled_takes_each_figure_s_mean_over_the_drawn_robots():
    a = {"key": "a", "status": "ok", "drive_l_bl_s": 1.0, "climb_l_m": 0.08}
    b = {"key": "b", "status": "ok", "drive_l_bl_s": 0.8, "climb_l_m": None}
    row = pooled([a, b])
    assert row["drive_l_bl_s"] == pytest.approx(0.9) and row["climb_l_m"] is None  # one robot failed: failed
    assert pooled([a, {**b, "status": "error"}]) is None and pooled([a, None]) is None and pooled([]) is None
    assert fitted_robots(0, 10, 3) == (10, 11, 12) and fitted_robots(4, 5, 0) == ()  # after the check's 0-9


def test_a_fit_over_drawn_robots_scores_their_mean(tmp_path):
    """--fit-robots 2 with no check: each profile is measured on drawn robots 0 and 1, and what the fit
    counts is their mean, as `run paper_targets` over those two robots measures them."""
    to = tmp_path / "to.json"
    to.write_text(json.dumps({"targets": {"drive_l_bl_s": 0.95}}))
    out = tmp_path / "fitted.json"
    result = runner.invoke(app, ["calibrate", "--to", str(to), "--factors", "wheel_speed", "--trials", "1",
                                 "--check-seeds", "0", "--fit-robots", "2", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    profile = json.loads(out.read_text())
    assert profile["fit_robots"] == [0, 1]
    runs = runner.invoke(app, ["run", "--calibration", "datasheet", "paper_targets", "--role", "fit", "--seeds", "2",
                              "--json"])  # the first trial is the datasheet twin
    assert runs.exit_code == 0, runs.output
    speeds = [r["drive_l_bl_s"] for r in json.loads(runs.output)["runs"]]
    assert speeds[0] != speeds[1]  # two physical trials
    assert profile["targets"]["drive_l_bl_s"]["measured"] == pytest.approx(sum(speeds) / 2, rel=1e-9)
    with pytest.raises(CalibrationError, match="a recording is one robot's"):
        calibration.fit(object(), robots=2)  # a recording's goals (anything but the targets'): refused


def test_calibrate_refuses_unknown_factors_and_a_missing_folder(tmp_path):
    result = runner.invoke(app, ["calibrate", "--factors", "warp", "--out", str(tmp_path / "p.json")])
    assert result.exit_code == 2 and "choose from" in result.output
    result = runner.invoke(app, ["calibrate", "--out", str(tmp_path / "no" / "p.json")])
    assert result.exit_code == 2 and "no folder" in result.output


def test_the_leg_between_is_measured_as_an_outcome_of_the_three_climbs():
    """Held out: on the datasheet twin a 158.5 mm leg climbs between S and L (111.9 < 122.5 < 127.8 mm on the
    full search); on `paper` it climbs above L (docs/calibration.md: a shorter leg coasts under a sweep)."""
    from flipwalker.experiments import targets
    from flipwalker.experiments.harness import Conditions, under
    from flipwalker.sim import profile

    assert TARGET["climb_between"].role == "held-out" and TARGET["climb_between"].outcome
    assert targets.BETWEEN.leg_length == pytest.approx(0.1585)
    assert targets.leg_between(0, {}) == 1.0
    with under(Conditions(False, 0.0, profile.load("paper"))):
        assert targets.leg_between(0, {}) == 0.0
    assert targets.leg_between(0, {"climb_s_m": 0.2, "climb_l_m": 0.3}) == 0.0  # the known climbs are reused
    assert targets.leg_between(0, {"climb_s_m": None, "climb_l_m": 0.3}) is None


def test_the_cot_at_fig5s_pace_is_held_out_and_reuses_the_operated_run_where_that_waits_as_long():
    from flipwalker.experiments import targets
    from flipwalker.experiments.harness import Conditions, under
    from flipwalker.experiments.operator import PAUSE_S

    t = TARGET["cot_flip_fig5"]
    assert t.role == "held-out" and t.paper == TARGET["cot_flip"].paper and t.tolerance == 0.20
    with under(Conditions(False, PAUSE_S, None)):  # the datasheet twin: its operator is Fig. 5's already
        assert targets._at_fig5(0, {"cot_flip": 9.5}) == 9.5


def test_the_checks_outcomes_print_as_rates_with_their_interval_and_the_figures_as_means():
    from flipwalker.calibration.goals import TargetGoals
    from flipwalker.cli.calibrate import _over_robots

    goal = TargetGoals({"gap_crossed": 1.0, "climb_l_m": 0.078}, "paper")
    assert _over_robots(goal, "gap_crossed", {"values": [1.0, 1.0, 0.0, 1.0], "mean": 0.75}) == \
        "3 of 4 (30-95 % at 95 %)"
    assert _over_robots(goal, "climb_l_m", {"values": [0.08, 0.09], "mean": 0.085}) == "85"  # mm, the mean
    assert _over_robots(goal, "gap_crossed", {}) == "—"  # not checked


def test_the_ledge_reading_of_h_trial_is_held_out_and_comes_from_the_hinges_search():
    from flipwalker.design.params import MODEL_S
    from flipwalker.experiments import targets

    for key in ("climb_l", "climb_s"):
        hinge, ledge = TARGET[key + "_m"], TARGET[key + "_ledge_m"]
        assert ledge.role == "held-out" and (ledge.paper, ledge.tolerance) == (hinge.paper, hinge.tolerance)
    h, top = targets._climbs(MODEL_S, 0)
    half = (MODEL_S.r + MODEL_S.R) / 2  # the hinge sits half a segment's thickness above the deck it rests on
    assert top > 0.02 and h - top == pytest.approx(half, abs=0.001)


def test_a_fit_on_a_base_profile_keeps_its_factors_and_fits_only_the_mechanism_named(tmp_path):
    """--base paper --factors servo_pwm_ratio: the shipped fit's factors stay as they are, the servo's pulses
    are fitted to the flipping CoT; a --base that names no profile is one line, exit 2."""
    to, out = tmp_path / "to.json", tmp_path / "p.json"
    to.write_text(json.dumps({"targets": {"cot_flip": 16.98}}))
    result = runner.invoke(app, ["calibrate", "--to", str(to), "--base", "paper", "--factors", "servo_pwm_ratio",
                                 "--trials", "2", "--workers", "2", "--check-seeds", "0", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "first trial, on paper" in result.output
    profile, paper = json.loads(out.read_text()), calibration_profile("paper")
    assert profile["free"] == ["servo_pwm_ratio"] and profile["base"] == "paper"
    assert profile["physics_step_s"] == model.TIMESTEP  # what it was fitted at: it runs only there
    assert {k: v for k, v in profile["factors"].items() if k != "servo_pwm_ratio"} == {
        k: v for k, v in paper.items() if k != "servo_pwm_ratio"}
    assert 0.1 <= profile["factors"]["servo_pwm_ratio"] <= 60.0
    bad = runner.invoke(app, ["calibrate", "--base", "nowhere.json", "--out", str(out)])
    assert bad.exit_code == 2 and "--base: no calibration 'nowhere.json'" in bad.output and "Traceback" not in bad.output
