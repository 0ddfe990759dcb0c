"""The 180 mm gap of Fig. 5: the paper's sequence (scripted) crosses it, the wheels alone do not."""

import math

import pytest
from typer.testing import CliRunner

from flipwalker import experiments, protocol
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.sim.terrain import Gap


def test_a_140_mm_gap_is_crossed_over_the_top_and_the_papers_180_mm_is_not_yet():
    # the script crosses 140 mm without touching the bottom; at 180 mm the bridge's cycle leaves segment a
    # propped on its edge with b hanging into the gap (docs/paper-errata.md: the gap is not reproduced)
    narrow = experiments.run_gap(MODEL_L, width=0.14)
    assert narrow.crossed and narrow.outcome == protocol.DONE and narrow.phases[0][0] == "flip to a bridge"
    assert all(b[1] >= a[2] - 1e-9 for a, b in zip(narrow.phases, narrow.phases[1:]))  # one phase after another
    paper = experiments.run_gap(MODEL_L)
    assert paper.width_m == pytest.approx(0.18) and not paper.crossed and paper.outcome.startswith("failed")
    shallow = experiments.run_gap(MODEL_L, depth=0.1)  # a bottom within reach is leaned on: not a crossing
    assert not shallow.crossed and "touched the bottom of the gap" in shallow.outcome


def test_driving_alone_falls_into_the_gap():
    drive = experiments.run_gap(MODEL_L, mode="drive")
    assert not drive.crossed and drive.outcome.startswith("failed")


@pytest.mark.parametrize("width", [0.0, -0.1, Gap.MAX_WIDTH + 0.01, math.nan])
def test_a_gap_out_of_range_is_a_clear_error(width):
    with pytest.raises(ValueError, match="gap width"):
        Gap(width)


def test_run_gap_prints_the_timeline_and_exits_1_when_it_does_not_cross():
    runner = CliRunner()
    crossed = runner.invoke(app, ["run", "gap", "--width", "140"])
    assert crossed.exit_code == 0 and "crossed in" in crossed.output and "flip to a bridge" in crossed.output
    fell = runner.invoke(app, ["run", "gap", "--mode", "drive", "--json"])
    assert fell.exit_code == 1 and '"crossed": false' in fell.output
    bad = runner.invoke(app, ["run", "gap", "--width", "900"])
    assert bad.exit_code == 2 and len(bad.output.strip().splitlines()) == 1
