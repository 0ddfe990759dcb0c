"""The odometry against the twin's truth over benchmarks/odometry.py's courses: a 9 m floor course that
drives, turns on the spot and flip-walks, and 10 m of flips with turns on river rocks."""

import json
import subprocess
import sys
from pathlib import Path

BENCHMARK = Path(__file__).resolve().parents[2] / "benchmarks" / "odometry.py"


def test_the_dead_reckoned_pose_ends_within_the_goal_on_the_floor_and_on_rocks():
    done = subprocess.run([sys.executable, str(BENCHMARK), "--terrains", "floor,rocks", "--seeds", "1", "--json"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    figures = json.loads(done.stdout)
    for run in figures["runs"]:
        assert run["failed"] == [] and run["distance_m"] > 8.0, run
        assert run["error_share"] <= figures["goal"][run["terrain"]], run
        assert abs(run["heading_error_deg"]) < 3.0, run
    floor = next(r for r in figures["runs"] if r["terrain"] == "floor")
    assert abs(floor["turned_deg"]) > 15  # the course did turn, so the heading was tested
