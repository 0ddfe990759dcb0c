"""Metres typed where the CLI takes millimetres (kilograms where it takes grams): one line with the value
meant, exit 2, before any twin is built."""

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.cli.designs import FIELDS
from flipwalker.cli.lengths import SMALLEST
from flipwalker.design.params import PRESETS

runner = CliRunner()


def one_line(args) -> str:
    result = runner.invoke(app, args)
    text = result.output.strip()
    assert result.exit_code == 2 and "\n" not in text and "Traceback" not in text, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    return text


@pytest.mark.parametrize("args, meant", [
    (["run", "step", "--height", "0.08"], "--height 0.08 mm: too small; did you mean 80 mm?"),
    (["run", "coop", "--obstacle", "stage", "--height", "0.05"], "--height 0.05 mm: too small; did you mean 50 mm?"),
    (["run", "gap", "--width", "0.18"], "--width 0.18 mm: too small; did you mean 180 mm?"),
    (["run", "gap", "--placement", "0.02"], "--placement 0.02 mm: too small; did you mean 20 mm?"),
    (["run", "gap", "--approach", "0.1"], "--approach 0.1 mm: too small; did you mean 100 mm?"),
    (["run", "climb", "--drop", "0.08"], "--drop 0.08 mm: too small; did you mean 80 mm?"),
    (["run", "step", "--height", "30", "--approach", "0.3"], "--approach 0.3 mm: too small; did you mean 300 mm?"),
    (["run", "terrain", "--surface", "snow", "--snow-depth", "0.1"],
     "--snow-depth 0.1 mm: too small; did you mean 100 mm?"),
    (["run", "flat", "--distance", "2.5"], "--distance 2.5 mm: too small; did you mean 2500 mm?"),
    (["design", "solve", "--height", "0.078"], "--height 0.078 mm: too small; did you mean 78 mm?"),
    (["run", "flat", "--leg", "0.165"], "--leg 0.165 mm: too small; did you mean 165 mm?"),
    (["design", "--mass", "0.778"], "--mass 0.778 g: too small; did you mean 778 g?"),
    (["design", "--leg", "0.001"], "--leg 0.001 mm: too small: at least 10 mm"),
])
def test_metres_typed_get_the_millimetres_meant(args, meant):
    assert one_line(args) == f"error: {meant}"


@pytest.mark.parametrize("option", sorted(o for o in FIELDS if o in SMALLEST))
def test_every_design_length_typed_in_metres_is_caught(option):
    field, factor, unit, _ = FIELDS[option]
    typed = getattr(PRESETS["S"], field)  # Model S's value in SI: what typing metres (kilograms) gives
    meant = typed / factor
    assert one_line(["design", "--" + option.replace("_", "-"), f"{typed:g}"]) == (
        f"error: --{option.replace('_', '-')} {typed:g} {unit}: too small; did you mean {1e3 * typed:g} {unit}?")
    assert SMALLEST[option][0] <= meant / 3 and SMALLEST[option][1] == unit  # both presets stay well above


def test_zero_where_allowed_and_small_plausible_values_still_run():
    assert runner.invoke(app, ["design", "--tip-radius", "1", "--json"]).exit_code == 0
    assert runner.invoke(app, ["design", "solve", "--height", "6"]).exit_code == 0
    # a drop of 0 is a climb from the floor: not caught as metres (it runs; the twin's answer is its own)
    assert "too small" not in runner.invoke(app, ["run", "climb", "--drop", "0", "--json"]).output
