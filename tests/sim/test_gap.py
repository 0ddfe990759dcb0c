"""The 180 mm gap of Fig. 5: the cross_gap maneuver crosses it, the wheels alone do not."""

import json
import math

import pytest
from typer.testing import CliRunner

from flipwalker import experiments, protocol
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.sim.terrain import Gap


def test_the_papers_180_mm_gap_is_crossed_over_the_top_by_the_maneuver_with_its_timeline():
    for seed in (0, 1):
        r = experiments.run_gap(MODEL_L, seed=seed)
        assert r.width_m == pytest.approx(0.18) and r.crossed and r.outcome == protocol.DONE, r
    names = [p[0] for p in r.phases]
    assert names[:4] == ["flip to a bridge", "reposition: back until the bridge's legs find the near side",
                         "flip onto the far segment", "flip ahead onto the far side"], names
    assert all(b[1] >= a[2] - 1e-9 for a, b in zip(r.phases, r.phases[1:]))  # one phase after another
    assert r.flips_ok >= 8 and r.placement_m == experiments.gap.PLACEMENT


def test_where_the_operator_puts_the_robot_decides_180_mm():
    # the bridge needs both its ends on a platform: from the edge itself its near end slips off, from 40 mm
    # short its far end does (docs/paper-errata.md: the window is 5-30 mm)
    for placement in (0.0, 0.04):
        r = experiments.run_gap(MODEL_L, placement=placement)
        assert not r.crossed and r.outcome.startswith("failed: flip failed"), (placement, r.outcome)


def test_driving_alone_falls_into_the_gap():
    drive = experiments.run_gap(MODEL_L, mode="drive")
    assert not drive.crossed and drive.outcome.startswith("failed")


@pytest.mark.parametrize("width", [0.0, -0.1, Gap.MAX_WIDTH + 0.01, math.nan])
def test_a_gap_out_of_range_is_a_clear_error(width):
    with pytest.raises(ValueError, match="gap width"):
        Gap(width)


def test_run_gap_prints_the_timeline_and_exits_1_when_it_does_not_cross():
    runner = CliRunner()
    crossed = runner.invoke(app, ["run", "gap", "--width", "140", "--seeds", "2"])
    assert crossed.exit_code == 0 and "crossed in 2 of 2 tries (34-100 % at 95 %)" in crossed.output, crossed.output
    assert "flip to a bridge" in crossed.output
    fell = runner.invoke(app, ["run", "gap", "--mode", "drive", "--json"])
    data = json.loads(fell.output)
    assert fell.exit_code == 1 and not data["crossed"] and data["successes"] == 0 and "widths" not in data
    bad = runner.invoke(app, ["run", "gap", "--width", "900"])
    assert bad.exit_code == 2 and len(bad.output.strip().splitlines()) == 1


def test_told_how_far_the_edge_is_the_maneuver_drives_up_to_it_and_crosses():
    r = experiments.run_gap(MODEL_L, approach=0.3)
    assert r.crossed and r.placement_m == 0.3 and r.phases[0][0] == "drive to the edge", r
    assert 0.9 < r.phases[0][2] < 1.3  # 280 mm at about 0.28 m/s, from rest
