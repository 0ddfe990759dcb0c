"""PPO (stable-baselines3) on FlipWalker-v0 with one CPU thread: the mean episode return of the untrained
policy and of the trained one, both on the same fixed seeds (deterministic actions).

The short run of docs/learning.md (about 2.5 minutes of CPU on one core):

    python examples/train_ppo.py --timesteps 50000 --seed 0 --out ppo_flipwalker.zip

Needs the `learn` extra (torch and stable-baselines3); without it this prints the install command in one
line and exits 2. Besides the return it reports what the policy does, from the env's info and observation:
the centroid's mean speed along +x and the share of steps spent stacked (|joint bend| > 3/4 pi).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")  # one thread, before torch starts its pool

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import flipwalker.envs  # noqa: E402, F401  (registers FlipWalker-v0)
from flipwalker.versions import stamped  # noqa: E402

ENV_ID = "FlipWalker-v0"
EVAL_SEEDS = tuple(range(1000, 1005))  # before and after training alike (training resets from --seed)
STACKED = 0.75 * math.pi  # |bend| beyond which one segment lies on the other
INSTALL = ("needs torch and stable-baselines3: pip install 'flipwalker[learn]' (CPU only: first "
           "pip install torch --index-url https://download.pytorch.org/whl/cpu; see docs/learning.md)")


class Missing(Exception):
    """torch or stable-baselines3 is not installed; the message says how to install them."""


def learning():
    """stable_baselines3.PPO with torch held to one thread; Missing (with INSTALL) without them."""
    try:
        import torch
        from stable_baselines3 import PPO
    except ImportError:
        raise Missing(INSTALL) from None
    torch.set_num_threads(1)
    return PPO


def episode(env, policy, seed: int) -> dict:
    """One episode from reset(seed): its return, steps, the centroid's mean x speed, the stacked share and
    the mean action (clipped to the box: leg a, leg b, wheel left, wheel right)."""
    obs, info = env.reset(seed=seed)
    start, last = info["centroid"], info
    total, steps, stacked, done, actions = 0.0, 0, 0, False, np.zeros(4)
    while not done:
        action = policy(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total, steps, actions = total + reward, steps + 1, actions + np.clip(action, -1.0, 1.0)
        stacked += bool(abs(obs[16]) > STACKED)
        last = info if "centroid" in info else last  # a diverged step has only info["error"]
        done = terminated or truncated
    seconds = last["time_s"] or env.unwrapped.dt
    return {"return": total, "steps": steps, "speed_m_s": (last["centroid"][0] - start[0]) / seconds,
            "stacked_share": stacked / steps, "mean_action": (actions / steps).tolist(), "diverged": "error" in info}


def evaluate(policy, seeds=EVAL_SEEDS, env_id: str = ENV_ID) -> dict:
    """`policy` (observation -> action) over one episode per seed: the means and every episode."""
    env = gym.make(env_id)
    try:
        runs = [episode(env, policy, seed) for seed in seeds]
    finally:
        env.close()
    mean = {key: float(np.mean([r[key] for r in runs])) for key in ("return", "speed_m_s", "stacked_share")}
    return {"mean_return": mean["return"], "speed_m_s": mean["speed_m_s"], "stacked_share": mean["stacked_share"],
            "mean_action": np.mean([r["mean_action"] for r in runs], axis=0).tolist(),
            "returns": [r["return"] for r in runs], "seeds": list(seeds), "episodes": runs}


def zero_policy(obs):
    """Legs at 0, wheels off: the robot lies still (a baseline that needs no torch)."""
    return np.zeros(4, dtype=np.float32)


def deterministic(model):
    """The model's mean action as an observation -> action function."""
    return lambda obs: model.predict(obs, deterministic=True)[0]


def train(timesteps: int, seed: int = 0, seeds=EVAL_SEEDS, out: str | None = None) -> dict:
    """Train PPO (stable-baselines3's defaults: docs/learning.md says why) for `timesteps`; the evaluation
    before and after, wall and CPU seconds of the training alone. Saves the policy to `out` (.zip) when
    given. Missing without torch."""
    ppo = learning()
    model = ppo("MlpPolicy", gym.make(ENV_ID), seed=seed, device="cpu", verbose=0)
    before = evaluate(deterministic(model), seeds)
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=timesteps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    after = evaluate(deterministic(model), seeds)
    if out:
        model.save(out)
    return {"env": ENV_ID, "timesteps": int(model.num_timesteps), "seed": seed, "train_wall_s": wall,
            "train_cpu_s": cpu, "steps_per_s": model.num_timesteps / wall, "before": before, "after": after,
            "saved": out, "learn_versions": _learn_versions()}


def _learn_versions() -> dict:
    from importlib import metadata

    return {name: metadata.version(name) for name in ("torch", "stable-baselines3", "gymnasium")}


def summary(r: dict) -> list[str]:
    """The run in a few lines: before -> after, and what the trained policy does."""
    b, a = r["before"], r["after"]
    return [
        "PPO on %s, %d timesteps, seed %d: %.0f s of training, %.0f s of CPU (one thread, %.0f steps/s)"
        % (r["env"], r["timesteps"], r["seed"], r["train_wall_s"], r["train_cpu_s"], r["steps_per_s"]),
        "  mean return over seeds %s: untrained %.3f -> trained %.3f"
        % (",".join(map(str, b["seeds"])), b["mean_return"], a["mean_return"]),
        "  speed along +x: untrained %.3f m/s -> trained %.3f m/s; time stacked: %.0f%% -> %.0f%%"
        % (b["speed_m_s"], a["speed_m_s"], 100 * b["stacked_share"], 100 * a["stacked_share"]),
        "  trained mean action: legs a %+.2f, b %+.2f (x 135 deg); wheels left %+.2f, right %+.2f (duty)"
        % tuple(a["mean_action"]),
    ]


def positive(text: str) -> int:
    """argparse type: a whole number above 0."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text}: must be a positive whole number")
    return value


class Parser(argparse.ArgumentParser):
    """argparse, but a bad option is one line (no usage block), exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {message}\n")


def main(argv=None) -> int:
    parser = Parser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=positive, default=50_000, help="environment steps to train")
    parser.add_argument("--seed", type=int, default=0, help="PPO's and the training env's seed")
    parser.add_argument("--out", help="save the trained policy here (a stable-baselines3 .zip)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.out and not Path(args.out).resolve().parent.is_dir():
        print(f"--out {args.out}: its folder does not exist", file=sys.stderr)
        return 2
    try:
        result = train(args.timesteps, args.seed, out=args.out)
    except Missing as e:
        print(f"train_ppo.py {e}", file=sys.stderr)
        return 2
    print(json.dumps(stamped(result)) if args.json else "\n".join(summary(result)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
