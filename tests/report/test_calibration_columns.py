"""The report's calibration columns (report/calibration.py): paper | datasheet twin | calibrated twin, each
twin's residual and met, built from given measurements (no twin runs), and what the fit cannot match."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.experiments.targets import TARGET, TARGETS, loss
from flipwalker.report import calibration, markdown
from flipwalker.report.html import page

DATASHEET = {"climb_l_m": 0.126, "climb_s_m": 0.111, "climb_l_ledge_m": 0.110, "climb_s_ledge_m": 0.095,
             "drive_l_bl_s": 1.155, "drive_s_bl_s": 1.379, "flip_l_bl_s": 0.181, "cot_flip": 9.17, "cot_flip_fig5": 9.17,
             "cot_drive": 4.05, "gap_crossed": 1.0, "stage_alone": 1.0, "stage_two": 1.0, "frame_two": 1.0,
             "climb_between": 1.0}
CALIBRATED = {**DATASHEET, "climb_l_m": 0.1085, "climb_l_ledge_m": 0.0925, "drive_l_bl_s": 0.976, "cot_drive": 4.66,
              "gap_crossed": 0.0, "cot_flip_fig5": 15.7,
              "drive_s_bl_s": None}  # a drive that did not end done: unmeasured


def _section(robots=None, stated=None):
    return calibration.section("paper", {"datasheet": DATASHEET, "calibrated": CALIBRATED}, robots, 0, stated, 12.0)


def _rows(s):
    return {r["target"]: r for r in s["rows"]}


def test_one_row_per_target_with_its_role_units_residuals_and_met():
    s = _section()
    rows = _rows(s)
    assert list(rows) == [t.name for t in TARGETS] and s["drawn"] == 0 and s["profile"] == "paper"
    assert {r["role"] for r in s["rows"]} == {"fit", "held-out"}
    climb = rows["climb_l_m"]
    assert climb["unit"] == "mm" and climb["paper"] == pytest.approx(78.0)
    assert climb["datasheet"] == pytest.approx(126.0) and climb["calibrated"] == pytest.approx(108.5)
    assert climb["datasheet_residual"] == pytest.approx(126.0 / 78.0 - 1)
    assert climb["calibrated_residual"] == pytest.approx(108.5 / 78.0 - 1)
    assert not climb["datasheet_met"] and not climb["calibrated_met"]
    drive = rows["drive_l_bl_s"]
    assert drive["unit"] == "BL/s" and drive["calibrated_residual"] == pytest.approx(0.976 / 0.95 - 1)
    assert not drive["datasheet_met"] and drive["calibrated_met"]  # 22 % over a 10 % tolerance, then 3 %
    unmeasured = rows["drive_s_bl_s"]
    assert unmeasured["calibrated"] is None and unmeasured["calibrated_residual"] is None
    assert not unmeasured["calibrated_met"]
    gap = rows["gap_crossed"]
    assert gap["unit"] == "yes/no" and gap["paper"] is True and gap["datasheet"] is True and gap["calibrated"] is False
    assert gap["datasheet_met"] and not gap["calibrated_met"] and gap["role"] == "held-out"
    alone = rows["stage_alone"]  # the paper: one robot fails the stage; both twins climb it
    assert alone["paper"] is False and alone["datasheet"] is True and not alone["datasheet_met"]
    assert rows["cot_flip"]["unit"] == "-"
    assert s["loss"] == {"datasheet": pytest.approx(loss(DATASHEET)), "calibrated": pytest.approx(loss(CALIBRATED))}
    json.dumps(s)  # the --json key's value as it stands


def test_the_markdown_table_shows_the_paper_both_twins_and_what_is_missed():
    s = _section()
    text = "\n".join(calibration.lines(s))
    assert "## Calibration: paper | datasheet twin | calibrated twin" in text
    table = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(table) == 1 + len(TARGETS) and all(line.count(" | ") == table[0].count(" | ") for line in table)
    assert "| ledge climb, Model L | fit | mm | 78 | 15 % | 126 | +62 % | 108.5 | +39 % | no → no |" in text
    assert "| the 180 mm gap crossed, Model L | held out | yes/no | yes | equal | yes | same | no | differs | " \
           "yes → no |" in text
    assert "| driving speed, Model S | fit | BL/s | 1.1 | 10 % | 1.379 | +25 % | — | unmeasured | no → no |" in text
    why = text[text.index("### What the fit cannot match, and why"):]
    missed = [line for line in why.splitlines() if line.startswith("- **")]
    assert [m.split("**")[1] for m in missed] == [TARGET[n].label for n in (
        "climb_l_m", "climb_s_m", "climb_l_ledge_m", "climb_s_ledge_m", "drive_s_bl_s", "cot_flip", "cot_drive",
        "gap_crossed", "stage_alone")]
    assert "22 points nearer the paper than the datasheet twin" in why  # +62 % to +39 %
    assert "the profile lost it" in why and "docs/calibration.md" in why
    assert "Met by `paper`: driving speed, Model L;" in why


def test_a_reason_the_profile_states_comes_before_the_docs():
    s = _section(stated={"cot_flip": "the servos' holding current is not modelled."})
    line = next(m for label, m in calibration.misses(s) if label == TARGET["cot_flip"].label)
    assert "Why: the servos' holding current is not modelled (the profile's JSON)." in line
    assert calibration.reasons("paper") == {}  # the shipped profile states none: the docs' lines stand


def test_drawn_robots_give_a_mean_a_range_and_4_of_5_for_outcomes(tmp_path):
    crossed = [{**CALIBRATED, "gap_crossed": v, "climb_l_m": h} for v, h in
               zip((1.0, 1.0, 1.0, 1.0, 0.0), (0.106, 0.108, 0.110, 0.111, None))]
    s = _section({"datasheet": [DATASHEET] * 5, "calibrated": crossed})
    rows = _rows(s)
    assert s["drawn"] == 5
    gap = rows["gap_crossed"]["calibrated_drawn"]
    assert gap["yes"] == 4 and gap["agree"] == 4 and gap["met"]  # 4 of 5 carry the claim
    assert not rows["stage_alone"]["datasheet_drawn"]["met"]  # 0 of 5 fail it as the paper's robot did
    climb = rows["climb_l_m"]["calibrated_drawn"]
    assert climb["measured"] == 4 and climb["mean"] == pytest.approx(108.75)
    assert (climb["low"], climb["high"]) == (pytest.approx(106.0), pytest.approx(111.0))
    text = "\n".join(calibration.lines(s))
    assert "108.8 (106-111), +39 %, 4 of 5 measured" in text and "4 of 5 yes" in text
    assert "equal (4 of 5 drawn)" in text
    why = text[text.index("### What the fit cannot match"):]
    assert "the 180 mm gap crossed" in why  # missed on the mean robot, met over the drawn ones: still listed


def test_the_report_and_its_page_carry_the_section_only_when_given():
    data = {"command": "flipwalker report", "seed": 0, "distance_m": 2.5, "versions": {}, "sections": []}
    assert "Calibration:" not in markdown(data)
    section = _section()
    with_it = {**data, "calibration_columns": section}
    assert "## Calibration: paper | datasheet twin | calibrated twin" in markdown(with_it)
    html = page(with_it, "flipwalker report --calibration paper", {}, [], {"tables": 1.0, "figures": 0.0}, "L")
    assert "<h3>What the fit cannot match, and why</h3>" in html
    assert html.count("<tr>") == 1 + len(TARGETS) and "<code>paper</code>" in html
    assert calibration.jobs(None) == {} and calibration.data(None, 0, 0, {}, {}) == {}
    jobs = calibration.jobs("paper", 0, 2)
    assert sorted(jobs) == sorted(f"calibration {twin}{extra}" for twin in ("datasheet", "calibrated")
                                  for extra in ("", " drawn 0", " drawn 1"))
    assert jobs["calibration datasheet"][1] is None and jobs["calibration calibrated drawn 1"][2:4] == (1, True)


def test_drawn_robots_need_calibration_columns():
    refused = CliRunner().invoke(app, ["report", "--quick", "--calibration", "datasheet", "--drawn", "2"])
    assert refused.exit_code == 2 and "--drawn" in refused.output
