"""The gap's edge by the onboard camera (issue 22, docs/gap-edge.md): the detector's distance in the twin's
rendered frames, and the camera way from 0.6 m short of the edge into cross_gap's window and across."""

import pytest

from flipwalker.design.params import MODEL_L
from flipwalker.experiments import edge_camera
from flipwalker.experiments.gap_edge import RUN_UP, WINDOW, Approach, run_gap_edge
from flipwalker.sim.terrain import Gap
from flipwalker.experiments.harness import Run


@pytest.mark.parametrize("short", [0.07, 0.1])
def test_the_camera_reads_the_edge_within_10_mm_at_rest_on_drawn_robots(short):
    """Seeds 0-4 draw the robot, its IMU's bias tilting the pinhole by a fraction of a degree: the reading
    erred -4.9 to +8.3 mm at 100 mm when this test was written, -2.7 to +5.1 mm at 70 mm."""
    for seed in range(5):
        gap = Gap(edge=MODEL_L.segment_length / 2 + short, run_up=RUN_UP)
        ap = Approach(Run(MODEL_L, terrain=gap, seed=seed, spread=True))
        seen, near = ap.look()
        truth = ap.front_short(gap.edge)
        assert seen is not None and abs(seen - truth) < 0.010, (seed, seen, truth)
        assert 0.0 < seen - near < 0.003  # a pixel spans under 3 mm of floor this near


def test_the_window_is_below_the_frame():
    """The bottom row sees the ground 30-45 mm ahead of the front: the 5-30 mm window is out of sight."""
    ap = Approach(Run(MODEL_L, terrain=Gap(edge=0.5, run_up=RUN_UP), seed=0, spread=False))
    rows, behind = 240, ap.g.e + ap.g.end_radius - ap.cam_x
    nearest = edge_camera.nearest_ground(rows, ap.fovy, 0.02, ap.g.end_radius + ap.drop + ap.cam_z) - behind
    assert WINDOW[1] < nearest < 0.045


def test_the_camera_way_crosses_from_600_mm():
    r = run_gap_edge(MODEL_L, 0.6, "camera", seed=0, spread=True)
    assert r.outcome == "done" and r.crossed == 1.0, r
    assert WINDOW[0] <= r.handover_m <= WINDOW[1], r
