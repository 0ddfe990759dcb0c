"""flipwalker.units: the edge units both ways, and the CLI's mm options reaching the experiments as the same SI
floats, bit for bit, as the `/ 1000.0` and `* 1e-3` each site typed before (the values typed are ones where the
two differ in the last bit, but the drive's default 2500 mm)."""

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from flipwalker import units
from flipwalker.cli import app

runner = CliRunner()
TYPED = [0.0, 0.5, 1.0, 9.0, 13.0, 20.0, 78.0, 80.0, 100.0, 123.456, 180.0, 400.0, 2500.0]  # mm, as typed


def test_the_factors():
    assert units.MM == 1e-3 and units.G == 1e-3 and units.DEG == math.pi / 180.0
    assert units.MM_PER_M == 1e3 and units.G_PER_KG == 1e3


def test_mm_both_ways_keep_each_sites_arithmetic():
    for typed in TYPED:
        assert units.from_mm(typed) == typed / 1000.0  # the run commands' options
        metres = typed * units.MM  # the Design fields' and experiment Options' factor
        assert units.mm(metres) == 1e3 * metres == metres * 1e3
        assert units.mm(units.from_mm(typed)) == pytest.approx(typed, rel=1e-15, abs=0)
    assert units.from_mm(180) == 180 / 1000.0 == 0.18
    assert units.from_mm(9) == 9 / 1000.0 != 9 * units.MM  # why from_mm divides: the two differ in the last bit
    grid = np.linspace(0.0, 0.1, 7)
    assert np.array_equal(units.mm(grid), grid * 1e3)  # the report's (d, L) surface


def test_degrees_both_ways():
    for typed in (0.0, 45.0, 90.0, 270.0, 333.3):
        assert units.deg(typed * units.DEG) == pytest.approx(typed, rel=1e-15)
        assert units.deg(typed) == math.degrees(typed)


class Stop(Exception):
    """Raised by a fake experiment once it has what the CLI handed it."""


def handed(monkeypatch, module, name, args):
    """What `module.name` was called with when `flipwalker args` ran ({index or keyword: value})."""
    got = {}

    def fake(*a, **kw):
        got.update(enumerate(a), **kw)
        raise Stop

    monkeypatch.setattr(module, name, fake)
    result = runner.invoke(app, args)
    assert isinstance(result.exception, Stop), result.output
    return got


def test_the_clis_mm_options_reach_the_experiments_as_before(monkeypatch):
    from flipwalker import experiments
    from flipwalker.experiments import coop, terrain

    climb = handed(monkeypatch, experiments, "run_climb", ["run", "climb", "--drop", "36", "--leg", "172",
                                                           "--mass", "813"])
    assert climb[1] == 36 / 1000.0
    assert climb[0].leg_length == 172 * 1e-3 and climb[0].mass == 813 * 1e-3  # cli/designs' factors
    step = handed(monkeypatch, experiments, "run_step", ["run", "step", "--plain", "--height", "71", "--approach",
                                                         "43", "--seeds", "1"])
    assert (step[1], step[2]) == (71 / 1000.0, 43 / 1000.0)
    gap = handed(monkeypatch, experiments, "run_gap", ["run", "gap", "--width", "102", "--placement", "26"])
    assert (gap[1], gap[4], gap["approach"]) == (102 / 1000.0, 26 / 1000.0, 0.0)
    gap = handed(monkeypatch, experiments, "run_gap", ["run", "gap", "--width", "102", "--approach", "59"])
    assert gap["approach"] == 59 / 1000.0
    assert handed(monkeypatch, experiments, "run_flip", ["run", "flat", "--distance", "703"])["distance"] == 703 / 1000.0
    drive = handed(monkeypatch, experiments, "run_drive", ["run", "flat", "--mode", "drive"])
    assert drive["distance"] == 2500.0 / 1000.0
    assert handed(monkeypatch, coop, "coop_trial", ["run", "coop", "--height", "51"])[2] == 51 / 1000.0
    snow = handed(monkeypatch, terrain, "run_terrain", ["run", "terrain", "--surface", "snow", "--snow-depth", "87"])
    assert snow["snow_depth"] == 87 / 1000.0


def test_design_solve_takes_the_height_by_the_factor(monkeypatch):
    from flipwalker.design import report

    assert handed(monkeypatch, report, "solve_report", ["design", "solve", "--height", "72"])[1] == 72 * 1e-3


def test_metres_are_shown_in_mm_as_before():
    from flipwalker.cli.obstacles import _step_line
    from flipwalker.cli.run import mm

    assert (mm(None), mm(0.0805), mm(0.18)) == ("—", f"{1e3 * 0.0805:.1f}", "180.0")
    line = _step_line("L", {"how": "climb_step", "climbed": True, "flips_ok": 4, "outcome": "done", "phases": []},
                      80.0, 0.12)
    assert line == "FlipWalker L, step 80 mm, 120 mm ahead, climb_step: climbed in 4 flips (done)"
