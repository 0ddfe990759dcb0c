"""The 180 mm gap of Fig. 5: the paper's sequence (scripted) crosses it, the wheels alone do not."""

import math

import pytest
from typer.testing import CliRunner

from flipwalker import experiments, protocol
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.sim.terrain import Gap


def test_the_papers_sequence_crosses_the_180_mm_gap_with_a_bridge_and_a_reposition():
    r = experiments.run_gap(MODEL_L)
    assert r.crossed and r.outcome == protocol.DONE and r.width_m == pytest.approx(0.18)
    names = [p[0] for p in r.phases]
    assert names[0] == "flip to a bridge" and any(n.startswith("reposition") for n in names)
    bridge = r.phases[1]
    assert bridge[3].startswith("failed: flip failed: segment b fell back")  # its legs find no floor: reposition
    assert all(b[1] >= a[2] - 1e-9 for a, b in zip(r.phases, r.phases[1:]))  # one phase after another
    assert r.sim_seconds < 30


def test_driving_alone_falls_into_the_gap_and_a_gap_wider_than_the_script_is_not_crossed():
    drive = experiments.run_gap(MODEL_L, mode="drive")
    assert not drive.crossed and drive.outcome.startswith("failed: the wheels")
    wide = experiments.run_gap(MODEL_L, width=0.26)
    assert not wide.crossed and wide.outcome.startswith("failed")


@pytest.mark.parametrize("width", [0.0, -0.1, Gap.MAX_WIDTH + 0.01, math.nan])
def test_a_gap_out_of_range_is_a_clear_error(width):
    with pytest.raises(ValueError, match="gap width"):
        Gap(width)


def test_run_gap_prints_the_timeline_and_exits_1_when_it_does_not_cross():
    runner = CliRunner()
    crossed = runner.invoke(app, ["run", "gap", "--width", "180"])
    assert crossed.exit_code == 0 and "crossed in" in crossed.output and "reposition" in crossed.output
    fell = runner.invoke(app, ["run", "gap", "--mode", "drive", "--json"])
    assert fell.exit_code == 1 and '"crossed": false' in fell.output
    bad = runner.invoke(app, ["run", "gap", "--width", "900"])
    assert bad.exit_code == 2 and len(bad.output.strip().splitlines()) == 1
