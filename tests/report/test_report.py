"""`flipwalker report`: every row has the paper's value and ours, ours is computed, the Markdown and the doc."""

import json
import math
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flipwalker import report
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.experiments.harness import Conditions, under
from flipwalker.sim.profile import DATASHEET, DEFAULT, load

DOC = Path(__file__).resolve().parents[2] / "docs" / "reproduction.md"
COMPUTED = ("input", "model", "twin")


def rows(data):
    return {(r["section"], r["quantity"]): r for s in data["sections"] for r in s["rows"]}


def test_every_row_has_paper_and_ours_and_ours_is_computed(quick):
    assert quick["quick"] and quick["command"].endswith("--quick")
    all_rows = rows(quick).values()
    assert len(all_rows) > 40
    for r in all_rows:
        assert {"paper", "ours", "difference", "status", "kind"} <= r.keys() and r["status"]
        if r["kind"] in COMPUTED:
            assert isinstance(r["ours"], float) and math.isfinite(r["ours"]), r
        else:
            assert r["kind"] in ("data", "missing") and r["ours"] is None, r
        if isinstance(r["paper"], float) and r["ours"] is not None:
            assert r["difference"] == pytest.approx(r["ours"] - r["paper"])
    titles = [s["title"] for s in quick["sections"]]
    assert titles[0] == "Table 1, Model S" and titles[-1] == "Not reproduced yet"
    missing = [r for r in all_rows if r["kind"] == "missing"]
    assert all(r["status"].startswith("missing") for r in missing), missing  # each says what is missing
    last = quick["sections"][-1]["rows"]
    assert last and all(r["kind"] == "twin" for r in last)  # the rows that stood there are measured now


def test_presets_match_the_printed_table_and_the_twin_ran(quick):
    r = rows(quick)
    for key in ("S", "L"):
        inputs = [v for (s, _), v in r.items() if s == f"Table 1, Model {key}" and v["kind"] == "input"]
        assert len(inputs) == 6 and all(v["difference"] == pytest.approx(0, abs=1e-9) for v in inputs)
        flip = r[(f"Table 1, Model {key}", "maximum flipping speed (twin)")]
        assert flip["ours"] > 0 and "run failed" not in flip["status"]
    h = r[("Table 1, Model L", "climbing height h: eq. (3) vs h_trial")]
    assert h["paper"] == 78.0 and h["ours"] == pytest.approx((173.5 - 32) / math.sqrt(2) - 26.8, abs=1e-3)
    cot = r[("Section IV-C, cost of transport, Model L", "CoT flipping (twin)")]
    assert cot["paper"] == 16.98 and cot["ours"] > 0
    operated = r[("Section IV-C, cost of transport, Model L", "CoT flipping with the paper's operator (twin)")]
    table_2 = r[("Table 2, CoT and weight", "FlipWalker (flipping): CoT (twin)")]
    assert table_2["ours"] == operated["ours"] > cot["ours"]  # the paper's run: the operator's waits cost idle
    ground = [v for (s, _), v in r.items() if s.startswith("Terrains")]
    assert [v["quantity"].split(":")[0] for v in ground] == list(report.TERRAIN_TRIALS)
    assert all(re.search(r"\b[01] of 1 drawn robots \([0-9]+-[0-9]+ % at 95 %\) walked all 4 flips", v["status"]) and isinstance(v["paper"], str)
               and re.match(r"(not )?traversed \(pass: ", v["status"]) for v in ground)


def test_each_terrain_trial_has_flip_beside_drive_and_the_claims_are_measured(quick):
    from flipwalker.report import trials

    r = rows(quick)
    for table, *_ in trials.TRIALS:
        section = f"Terrain trial, Model L: {table}"
        for mode in ("flip", "drive"):
            passed = r[(section, f"{mode}: runs that passed, of 1")]
            assert passed["ours"] in (0.0, 1.0) and isinstance(passed["paper"], str)
            assert "within" in passed["status"] and r[(section, f"{mode}: mean speed")]["ours"] >= -1e-6  # a stuck
            # robot's creep (a drawn one sank into snow and slid back nanometres)
    grass = r[("Not reproduced yet", "artificial grass, river rocks, white marble, in a row: traversed (Fig. 6a)")]
    snow = r[("Not reproduced yet", "natural snow at -4 C with the magnetic plate (Fig. 6b)")]
    assert grass["kind"] == snow["kind"] == "twin" and "drive" in grass["status"] and "no plate" in snow["status"]


def test_a_terrain_passes_as_traversed_only_with_most_runs_done_and_the_floors_advance():
    from types import SimpleNamespace as Run

    seg = MODEL_L.segment_length
    good = [Run(outcome="done", distance_m=4 * 2 * seg)] * 4 + [Run(outcome="failed: x", distance_m=0.1)]
    assert report.traversed(good, 4, seg)
    assert not report.traversed(good[:3] + [Run(outcome="failed: x", distance_m=2.0)] * 2, 4, seg)  # 3 of 5
    short = [Run(outcome="done", distance_m=0.8 * 4 * 2 * seg)] * 5  # every flip, but the pair slipped back
    assert not report.traversed(short, 4, seg)


def l_rows(design):
    """Model L's Table 1, Section III-B and IV-C rows for `design`, from fresh quick seeded runs (what
    `reproduce` builds them from, without the sections that do not read the design's runs)."""
    runs, flips = report.twin_runs(design, report.QUICK), report.flip_section(design)
    built = (report.table_1("L", design, runs, flips, report.twin_climb(design, quick=True))
             + report.section_iii_b("L", flips) + report.section_iv_c(design, runs))
    return {(r["section"], r["quantity"]): r for r in json.loads(json.dumps(built))}


def test_ours_follows_the_design(quick):
    heavy = MODEL_L.with_(name="heavy", trial=None, mass=2 * MODEL_L.mass, leg_length=0.2)
    r, base = l_rows(heavy), rows(quick)
    h = ("Table 1, Model L", "climbing height h: eq. (3) vs h_trial")
    assert r[h]["ours"] == pytest.approx((200 - 32) / math.sqrt(2) - 26.8, abs=1e-3)
    weight = r[("Table 1, Model L", "weight")]
    assert weight["ours"] == pytest.approx(2 * 777.78) and "not the paper's preset" in weight["status"]
    for key in (("Section III-B, Model L", "torque to lift a flat segment off (errata E6)"),
                ("Section IV-C, cost of transport, Model L", "CoT driving (twin)")):
        assert r[key]["ours"] != pytest.approx(base[key]["ours"], rel=0.02)
    assert r[h]["paper"] == base[h]["paper"]  # the paper's column never moves


def test_markdown_has_the_command_and_one_table_per_section(quick):
    text = report.markdown(quick)
    assert "`flipwalker report --out docs/reproduction.md --quick`" in text.splitlines()[2]
    import mujoco
    assert f"MuJoCo {mujoco.__version__}" in text.splitlines()[2] and quick["versions"]["mujoco"] == mujoco.__version__
    columns = quick["calibration_columns"]  # the default report's: the shipped profile's section, after the rest
    assert text.count("\n## ") == len(quick["sections"]) + 1 and columns["profile"] == DEFAULT
    assert sum(line.startswith("| ") and not line.startswith(("| quantity", "| target")) for line in
               text.splitlines()) == len(rows(quick)) + len(columns["rows"])


def test_cli_writes_markdown_and_rejects_a_bad_path(tmp_path):
    runner = CliRunner()
    bad = runner.invoke(app, ["report", "--quick", "--out", str(tmp_path / "report.txt")])
    assert bad.exit_code == 2 and "must end in .md" in bad.output and "Traceback" not in bad.output
    missing = runner.invoke(app, ["report", "--quick", "--out", str(tmp_path / "no" / "r.md")])
    assert missing.exit_code == 2 and "no folder" in missing.output


@pytest.fixture(scope="module")
def full():
    """`flipwalker report`'s Markdown: the paper's 2.5 m runs, five seeds a terrain, on every core, on the shipped
    profile, with its calibration section over the CLI's drawn robots."""
    from flipwalker.cli.report import DRAWN

    with under(Conditions(profile=load(DEFAULT))):
        return report.markdown(report.reproduce(calibration=DEFAULT, drawn=DRAWN))


def test_the_committed_doc_is_what_the_report_prints_now(full):
    assert "Generated by `flipwalker report --out docs/reproduction.md`" in DOC.read_text()
    assert report.stale(DOC.read_text(), full) == []  # else: flipwalker report --out docs/reproduction.md


def test_a_stale_number_in_the_doc_is_found(full):
    text = DOC.read_text()
    line = next(line for line in text.splitlines() if "| twin |" in line)
    cells = line.split(" | ")
    cells[3] = "999"  # the "ours" column of the first twin row, as an old run might have left it
    doctored = text.replace(line, " | ".join(cells))
    found = report.stale(doctored, full)
    assert len(found) == 1 and cells[0][2:] in found[0] and "999" in found[0]


def test_same_seed_same_report(quick):
    with under(Conditions(profile=load(DEFAULT))):  # the report's robot: the shipped profile's
        again = l_rows(MODEL_L)  # every twin run is seeded: bit for bit the same numbers as the report's
    assert again and again == {key: row for key, row in rows(quick).items() if key in again}


def test_a_negative_seed_is_one_line_not_a_numpy_traceback():
    result = CliRunner().invoke(app, ["report", "--quick", "--seed", "-1"])
    assert result.exit_code == 2 and "--seed" in result.output and len(result.output.strip().splitlines()) == 1


def test_the_default_report_runs_the_shipped_profile_and_datasheet_runs_todays_twin(quick):
    result = CliRunner().invoke(app, ["report", "--quick", "--json", "--calibration", "datasheet"])
    assert result.exit_code == 0, result.output
    datasheet = json.loads(result.stdout)
    assert datasheet["command"].endswith("--quick --calibration datasheet") and quick["calibration"] == load(DEFAULT)
    assert datasheet["calibration"] == DATASHEET and "calibration_columns" not in datasheet
    speed = "maximum motor-driving speed (twin)"
    before, after = (rows(r)[("Table 1, Model L", speed)] for r in (datasheet, quick))
    assert abs(after["ours"] - 0.95) < abs(before["ours"] - 0.95)  # the fitted motors drive nearer the paper's
    assert "nothing fitted" in before["status"] and "calibration profile" in after["status"]
    refused = CliRunner().invoke(app, ["report", "--calibration", "nowhere"])
    assert refused.exit_code == 2 and "no calibration 'nowhere'" in refused.output
