"""`flipwalker design`: the report, --json, overrides in edge units, the surface PNG, solve, bad input."""

import json
import math

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.cli.designs import FIELDS

runner = CliRunner()
SQRT2 = math.sqrt(2.0)


def run(*args):
    return runner.invoke(app, ["design", *args])


def run_json(*args):
    result = run(*args, "--json")
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_a_retired_option_is_taken_for_one_release_with_one_warning_and_changes_nothing():
    result = run("--battery-voltage", "7.4", "--json")
    assert result.exit_code == 0 and json.loads(result.stdout) == run_json()
    assert result.stderr.strip().startswith("warning: --battery-voltage is ignored") and "no model reads it" in \
        result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert "--battery-voltage" not in run("--help").stdout and "battery_voltage" not in FIELDS


def test_report_shows_prediction_beside_trial_with_the_reason():
    result = run()
    assert result.exit_code == 0, result.output
    assert "73.26 mm" in result.stdout and "78.00 mm" in result.stdout and "+4.74 mm" in result.stdout
    assert "kinetic energy" in result.stdout
    s = run("--model", "S")
    assert "52.04 mm" in s.stdout and "42.50 mm" in s.stdout and "leg-tip radius" in s.stdout


def test_json_keys_and_values():
    data = run_json("--model", "L")
    assert data["climbing_height_mm"] == pytest.approx((173.5 - 32) / SQRT2 - 26.8, abs=1e-3)
    assert data["h_trial_mm"] == 78.0
    assert data["gamma_deg"] == pytest.approx(128.01, abs=0.01)
    assert data["min_flip_torque_nm"] > 0 and data["torque_margin"] == pytest.approx(
        2.06 / data["min_flip_torque_nm"], rel=1e-3)
    assert data["flip_servo"]["made_it"] and data["flip_time_s"] == data["flip_servo"]["flip_time_s"]
    return_stroke = (3 * math.pi / 4) / (math.radians(60) / 0.15)  # theta_max at the DS3225's no-load speed
    cycle = 4 * (data["flip_time_s"] + return_stroke)  # four flips per two body lengths (segments)
    assert data["flip_walk_bound_bl_s"] == pytest.approx(2 / cycle, abs=1e-3)
    assert data["segment_length_mm"] == 250.0
    assert [p["mode"] for p in data["cost_of_transport"]] == ["flipping", "driving"]
    assert run_json("--model", "s")["cost_of_transport"] is None  # the paper measured CoT on Model L only


def test_overrides_are_in_edge_units_and_make_a_custom_design():
    data = run_json("--leg", "200", "--offset", "20")
    assert data["model"] == "custom (from L)" and data["h_trial_mm"] is None
    assert data["climbing_height_mm"] == pytest.approx((200 - 32) / SQRT2 - 20, abs=1e-3)
    # Twice the mass (grams at the edge): the torque needs scale with the segment mass.
    heavy = run_json("--mass", "1555.56")
    assert heavy["min_flip_torque_nm"] == pytest.approx(2 * run_json()["min_flip_torque_nm"], rel=1e-3)
    # Giving a preset's own value keeps the preset.
    assert run_json("--model", "S", "--leg", "143.5")["h_trial_mm"] == 42.5
    gamma = run_json("--rom", "180")["gamma_deg"]  # theta_max 90 deg: tan gamma = L / d
    assert gamma == pytest.approx(math.degrees(math.atan(173.5 / 26.8)), abs=1e-3)


@pytest.mark.parametrize("args, needle", [
    (["--leg", "10"], "--leg 10 mm"), (["--leg", "-5"], "--leg"), (["--offset", "0"], "--offset"),
    (["--mass", "nan"], "--mass"), (["--rom", "400"], "--rom 400 deg"), (["--width", "-1"], "--width"),
    (["--inner-radius", "25"], "--inner-radius"), (["--servo-torque", "0"], "--servo-torque"),
    (["--battery-capacity", "-3000"], "--battery-capacity"), (["--idle-power", "-1"], "--idle-power"),
    (["--leg", "abc"], "--leg"), (["--model", "X"], "--model"), (["--bogus", "1"], "--bogus"),
    (["--restitution", "1"], "restitution"), (["--damping", "-1"], "damping"),
    (["--damping", "1e300"], "damping"),
    (["solve"], "--height"), (["solve", "--height", "x"], "--height"),
    (["solve", "--height", "-3"], "--height"),
    (["solve", "--height", "500"], "746.2 mm"), (["surface", "--out", "fig.txt"], ".png"),
])
def test_bad_input_is_one_red_line_and_exit_2(args, needle):
    result = run(*args)
    assert result.exit_code == 2
    text = result.output.strip()
    assert needle in text and text.startswith("error:") and "\n" not in text
    assert "Traceback" not in text
    assert result.exception is None or isinstance(result.exception, SystemExit)


def test_surface_png_is_written_and_not_blank(tmp_path):
    import matplotlib.image

    path = tmp_path / "fig.png"
    result = run("surface", "--out", str(path))
    assert result.exit_code == 0, result.output
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 30_000
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[0] > 300 and pixels.shape[1] > 600
    assert pixels[..., :3].std() > 0.1  # a figure, not an empty canvas
    custom = tmp_path / "custom.png"
    assert run("--leg", "200", "--offset", "15", "surface", "--out", str(custom)).exit_code == 0
    marked = matplotlib.image.imread(custom)  # the custom design is marked, so the picture changes
    assert marked.shape != pixels.shape or not (marked == pixels).all()
    bad = run("surface", "--out", str(tmp_path / "missing" / "fig.png"))
    assert bad.exit_code == 2 and "cannot write" in bad.output


def test_solve_answers_the_inverse():
    data = run_json("solve", "--height", "78")
    assert data["leg_for_offset_mm"] == pytest.approx(SQRT2 * (78 + 26.8) + 32, abs=1e-3)
    assert data["best_leg_mm"] == pytest.approx(SQRT2 * (78 + 5) + 32, abs=1e-3)
    text = run("--model", "S", "solve", "--height", "42.5")
    assert text.exit_code == 0 and "shortest leg" in text.stdout


@pytest.mark.parametrize("args", [[], ["surface"], ["solve"]])
def test_help(args):
    result = run(*args, "--help")
    assert result.exit_code == 0 and "Usage" in result.output


@pytest.mark.parametrize("option", sorted(FIELDS))
@pytest.mark.parametrize("value", ["-1", "nan"])
def test_every_design_option_rejects_bad_values_by_name(option, value):
    result = run("--" + option.replace("_", "-"), value)
    assert result.exit_code == 2
    text = result.output.strip()
    assert text.startswith(f"error: --{option.replace('_', '-')} {value} {FIELDS[option][2]}: allowed "), text


def test_errors_speak_in_the_units_typed_and_name_the_flag_typed():
    # the model checks in SI; the user typed millimetres (and may have typed another flag the check reads)
    leg = run("--leg", "-10").output.strip()
    assert leg == "error: --leg -10 mm: allowed a number > 0"
    offset = run("--offset", "500").output.strip()
    assert offset.startswith("error: --offset 500 mm: allowed") and "d = 500 mm" in offset and "0.5" not in offset
    short = run("--segment", "200").output.strip()
    assert short.startswith("error: --segment 200 mm:") and "segment length 200 mm" in short
    assert run("solve", "--height", "-10").output.strip().endswith("> 0 mm")
    assert run("--stacked-height", "120", "--json").exit_code == 0  # the robot's height, apart from solve's --height


def test_a_check_that_ties_fields_together_says_the_rule_then_the_values_typed():
    # it read "allowed L = 20 mm longer than the servo offset d = 26.8 mm", as if 20 mm were allowed
    assert run("--leg", "20").output.strip() == (
        "error: --leg 20 mm: allowed L longer than the servo offset d (its mount); here L = 20 mm, d = 26.8 mm")
    assert run("--segment", "200").output.strip() == (
        "error: --segment 200 mm: allowed d + L + R within the segment length (legs fold inside their segment); "
        "here d + L + R = 220.3 mm, segment length 200 mm")


def test_designs_that_cannot_climb_say_why():
    # theta_max = 85 deg: phi = pi + theta - 3 pi/2 = -5 deg, the leg points up at the end of its stroke.
    pointing_up = run_json("--rom", "170")
    assert pointing_up["contact_angle_deg"] == pytest.approx(-5.0)
    assert "phi <= 0" in pointing_up["explanation"]
    short = run_json("--leg", "40")  # (40 - 32)/sqrt2 - 26.8 < 0
    assert short["climbing_height_mm"] == pytest.approx(8 / SQRT2 - 26.8, abs=1e-3)
    assert "too short" in short["explanation"]
    result = run("--rom", "170", "solve", "--height", "50")
    assert result.exit_code == 2 and result.output.startswith("error: --rom")
