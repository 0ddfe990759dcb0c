"""examples/train_ppo.py and benchmarks/ppo_return.py without torch (as CI runs them: the learn extra is not
installed there), and the example's evaluation, which needs no torch. torch and stable-baselines3 are hidden
by stand-ins that fail to import, so these hold whether or not they are installed here."""

import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE, BENCHMARK = ROOT / "examples" / "train_ppo.py", ROOT / "benchmarks" / "ppo_return.py"
INSTALL = "pip install 'flipwalker[learn]'"


@pytest.fixture
def without_torch(tmp_path):
    """An environment in which `import torch` and `import stable_baselines3` raise ImportError."""
    for name in ("torch", "stable_baselines3"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "__init__.py").write_text(f"raise ImportError('{name} hidden by the test')\n")
    return dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(tmp_path), os.environ.get("PYTHONPATH")])))


def run(script, *args, env=None):
    return subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True, timeout=120,
                          env=env, cwd=ROOT)


def test_without_torch_the_example_names_the_install_command_in_one_line_and_exits_2(without_torch):
    done = run(EXAMPLE, "--timesteps", "2048", env=without_torch)
    assert done.returncode == 2, done.stderr
    assert done.stdout == "" and len(done.stderr.splitlines()) == 1, done.stderr
    assert INSTALL in done.stderr and "Traceback" not in done.stderr


def test_the_example_s_help_names_its_options(without_torch):
    done = run(EXAMPLE, "--help", env=without_torch)
    assert done.returncode == 0, done.stderr
    assert all(option in done.stdout for option in ("--timesteps", "--seed", "--out", "--json"))


@pytest.mark.parametrize("args, says", [(["--timesteps", "0"], "--timesteps"), (["--timesteps", "many"], "many"),
                                        (["--out", "no/such/folder/p.zip"], "no/such/folder")])
def test_bad_options_are_one_line_and_exit_2_before_any_training(without_torch, args, says):
    done = run(EXAMPLE, *args, env=without_torch)
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1, done.stderr
    assert says in done.stderr and INSTALL not in done.stderr  # refused before it looks for torch


@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_without_torch_the_benchmark_says_not_measured_in_one_line_and_exits_0(without_torch, json_flag):
    done = run(BENCHMARK, "--timesteps", "2048", *json_flag, env=without_torch)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    [line] = done.stdout.splitlines()
    reason = json.loads(line)["reason"] if json_flag else line
    assert reason.startswith("PPO return: not measured:") and INSTALL in reason


@pytest.fixture(scope="module")
def train_ppo():
    spec = importlib.util.spec_from_file_location("train_ppo", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_evaluating_a_policy_over_fixed_seeds_is_finite_and_repeatable(train_ppo):
    first, again = (train_ppo.evaluate(train_ppo.zero_policy, seeds=(3, 4)) for _ in range(2))
    assert first == again
    assert first["seeds"] == [3, 4] and len(first["returns"]) == 2
    assert all(math.isfinite(r) for r in first["returns"])
    assert [e["steps"] for e in first["episodes"]] == [500, 500]  # lying still: the TimeLimit ends it
    assert abs(first["speed_m_s"]) < 1e-3 and first["stacked_share"] == 0.0
    assert first["mean_return"] < 0  # no progress, and the idle draw costs energy


def test_the_evaluation_tells_driving_forward_from_lying_still(train_ppo):
    drive = train_ppo.evaluate(lambda obs: np.array([0.0, 0.0, 1.0, 1.0], dtype=np.float32), seeds=(3,))
    still = train_ppo.evaluate(train_ppo.zero_policy, seeds=(3,))
    assert drive["speed_m_s"] > 0.1  # wheels at full duty, flat: the twin drives at about 0.29 m/s
    assert drive["mean_return"] > still["mean_return"] + 1.0
