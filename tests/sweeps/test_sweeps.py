"""`flipwalker sweep climb`: the twin's climbing height over a (d, L) grid, in worker processes, beside eq. (3)."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker import sweeps
from flipwalker.cli import app
from flipwalker.cli.sweep import values_mm
from flipwalker.design.climbing import climbing_height
from flipwalker.design.params import MODEL_L


@pytest.fixture(scope="module")
def two_workers():
    # the second point is no design at all (the leg would be shorter than its mount): it must not stop the rest
    return sweeps.climb_sweep(MODEL_L, [0.0268], [0.1735, 0.02, 0.1435], workers=2)


def test_points_come_back_in_grid_order_with_eq_3_beside_the_twin(two_workers):
    assert [r["leg_length_m"] for r in two_workers] == [0.1735, 0.02, 0.1435]
    long, bad, short = two_workers
    assert long["model_h_m"] == pytest.approx(climbing_height(MODEL_L))
    for r in (long, short):
        assert r["error"] is None and r["twin_h_m"] > 0 and r["failure"].startswith("failed: ")
    assert long["twin_h_m"] > short["twin_h_m"]  # a longer leg climbs higher, in the twin as in eq. (3)
    assert "longer than the servo offset" in bad["error"] and bad["twin_h_m"] is None


def test_worker_processes_give_the_same_numbers_as_one_process(two_workers):
    alone = sweeps.climb_sweep(MODEL_L, [0.0268], [0.1435], workers=1)
    assert alone[0] == two_workers[2]  # every point is seeded: bit for bit the same


def test_ranges_are_read_in_mm_and_bad_ones_are_one_red_line():
    assert values_mm("leg", "130:150:10") == pytest.approx([0.13, 0.14, 0.15])
    assert values_mm("leg", "140,173.5") == pytest.approx([0.14, 0.1735])
    runner = CliRunner()
    for args in (["--leg", "150:130:10"], ["--leg", "a:b:c"], ["--offset", "-3"], ["--leg", "1:500:1"],
                 ["--plot", "out.svg"], ["--workers", "0"]):
        result = runner.invoke(app, ["sweep", "climb", *args])
        assert result.exit_code == 2, (args, result.output)
        assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1, result.output


def test_the_cli_prints_json_and_writes_the_figure(tmp_path):
    figure = tmp_path / "sweep.png"
    result = CliRunner().invoke(app, ["sweep", "climb", "--leg", "173.5", "--workers", "1", "--json",
                                      "--plot", str(figure)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["model"] == "L" and len(data["points"]) == 1 and data["points"][0]["twin_h_m"] > 0.07
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
