"""Every benchmark still runs (with its smallest arguments) and prints its figures. No speed is asserted
here: the figures are for docs/performance.md, and a shared test machine's timings would only be noise."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from flipwalker.versions import versions

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"

RUNS = {
    "design.py": (["--n", "20", "--repeat", "1"], "ratio"),
    "twin.py": (["--cycles", "1", "--repeats", "1"], "twin / bare step time"),
    "camera.py": (["--frames", "2", "--repeats", "1"], "onboard camera, 320 x 240"),  # a machine without
    # Mesa says "cannot render" per backend (tests/sim/test_twin.py checks that rendering works)
    "gait_speed.py": (["--settle", "0.25"], "fastest stable cycle"),
    "serve.py": (["--seconds", "1", "--requests", "10"], "round trip stop"),
    "env.py": (["--steps", "50", "--repeats", "1"], "ratio FlipWalker-v0 / Hopper-v5"),
    "firmware.py": ([], "heap at import"),  # without node it says so on that line (the test below)
    "estimator.py": (["--cycles", "1", "--seeds", "1", "--terrains", "floor", "--models", "L"],
                     "configuration estimate against the twin's truth"),
    "odometry.py": (["--terrains", "floor", "--seeds", "1"], "odometry against the twin's truth"),
    "calibrate.py": (["--trials", "2", "--workers", "1"], "projected 60-trial fit"),
    "stacked_drive.py": (["--seeds", "1", "--models", "S", "--terrains", "floor", "--parts", "straight", "transitions"],
                         "driving stacked (b on the wheeled a) beside flat"),
    "ppo_return.py": (["--timesteps", "2048", "--episodes", "1"], "PPO return"),  # without torch (CI): "not
    # measured" in one line (tests/envs/test_train_ppo_example.py)
    "sweep.py": (["--points", "3", "--cycles", "1", "--repeats", "1", "--bare-runs", "1"], "scaling 2 / 1 workers, dask"),
    "ribbon_joint.py": (["1e5,10", "--repeats", "1", "--no-climb"], "joint 1e5,10: walk"),
    "convergence.py": (["--steps", "5,2.5", "--role", "drive_l_bl_s"], "over the finest step's figure"),
}


def test_every_benchmark_is_covered():
    assert sorted(p.name for p in BENCHMARKS.glob("*.py")) == sorted(RUNS)


@pytest.mark.parametrize("script", sorted(RUNS))
def test_the_benchmark_runs_and_prints_its_figures(script):
    args, expected = RUNS[script]
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), *args], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert expected in done.stdout, done.stdout[-2000:]
    assert "Traceback" not in done.stderr, done.stderr[-2000:]


@pytest.mark.parametrize("script", ["design.py", "twin.py", "convergence.py"])
def test_a_benchmark_s_json_says_what_it_ran_on(script):
    args, _ = RUNS[script]
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), *args, "--json"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout)["versions"] == versions()


def test_the_firmware_benchmark_without_node_prints_the_sizes_and_says_why_not_the_heap_in_one_line(tmp_path):
    env = dict(os.environ, PATH=str(tmp_path))  # an empty folder: no node, no npm
    done = subprocess.run([sys.executable, str(BENCHMARKS / "firmware.py")], capture_output=True, text=True,
                          timeout=300, env=env)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr[-2000:]
    heap = [line for line in done.stdout.splitlines() if "heap" in line]
    assert heap == ["heap at import: not measured: node and npm are needed to run MicroPython (WebAssembly); "
                    "install nodejs"], done.stdout
    assert any(line.startswith("total ") for line in done.stdout.splitlines())


def test_the_convergence_benchmark_refuses_a_step_the_twin_refuses_in_one_line():
    done = subprocess.run([sys.executable, str(BENCHMARKS / "convergence.py"), "--steps", "5,3"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr[-2000:]
    assert "--steps: 3 ms: " in done.stderr and "divides the 20 ms gait tick" in done.stderr


def test_the_convergence_benchmark_over_drawn_robots_is_their_mean_not_the_mean_robot():
    def drive(*extra):
        done = subprocess.run([sys.executable, str(BENCHMARKS / "convergence.py"), "--steps", "5", "--role",
                               "drive_l_bl_s", "--json", *extra], capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
        report = json.loads(done.stdout)
        return report["seeds"], report["runs"][0]["targets"]["drive_l_bl_s"]

    (none, mean_robot), (two, drawn) = drive(), drive("--seeds", "2")
    assert (none, two) == (0, 2)
    assert drawn != pytest.approx(mean_robot, rel=1e-3)  # two robots' drawn wheels and frictions move the drive
