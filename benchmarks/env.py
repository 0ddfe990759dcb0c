"""Gymnasium speed: FlipWalker-v0 env steps per second beside Gymnasium's own Hopper-v5, same machine, same run.

Both are made with `gymnasium.make` (TimeLimit and checker wrappers included, as a user gets them), reset
with a seed and stepped with the same kind of policy: uniform random actions drawn from a seeded
generator beforehand, so drawing them is not timed; an episode that ends is reset (timed, as in training).
One FlipWalker step is one 20 ms gait tick (4 physics steps of 5 ms, IMU noise, power model, cable joint);
one Hopper step is 4 physics steps of 2 ms. Pinned to one core; prints the best of N runs of each, steps
per second of this thread's CPU time (what a dedicated core gives: a shared machine deschedules us, and CPU
time does not count that; the envs are measured in turn, so wall time compares them across moments the
machine was busy differently) and of wall time beside it, simulated time per CPU second, and the ratio
FlipWalker / Hopper of the CPU figures.

    .venv/bin/python benchmarks/env.py [--steps 2000] [--repeats 3] [--json]
"""

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import flipwalker.envs  # noqa: E402, F401  (registers FlipWalker-v0)
from flipwalker.versions import stamped  # noqa: E402

ENVS = ("FlipWalker-v0", "Hopper-v5")


def steps_per_second(env_id, steps, seed=0):
    """(env steps per CPU second, per wall second, simulated s per env step) over `steps` random-action steps."""
    env = gym.make(env_id)
    actions = np.random.default_rng(seed).uniform(env.action_space.low, env.action_space.high,
                                                  (steps, *env.action_space.shape)).astype(env.action_space.dtype)
    env.reset(seed=seed)
    cpu, start = time.thread_time(), time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    cpu, wall = time.thread_time() - cpu, time.perf_counter() - start
    dt = env.unwrapped.dt
    env.close()
    return steps / cpu, steps / wall, dt


def measure(steps=2000, repeats=3):
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    out = {"steps": steps, "repeats": repeats}
    for env_id in ENVS:
        runs = [steps_per_second(env_id, steps) for _ in range(repeats)]
        best = max(r[0] for r in runs)
        out[env_id] = {"steps_per_s": best, "all_steps_per_s": [r[0] for r in runs],
                       "wall_steps_per_s": [r[1] for r in runs], "sim_s_per_step": runs[0][2],
                       "real_time_factor": best * runs[0][2]}
    out["ratio"] = out[ENVS[0]]["steps_per_s"] / out[ENVS[1]]["steps_per_s"]
    return out


def report(r):
    print("env steps per CPU second, random actions, one core, best of %d x %d steps (gymnasium.make, wrappers on)"
          % (r["repeats"], r["steps"]))
    for env_id in ENVS:
        e = r[env_id]
        print("  %-14s %8.0f steps/s  (%.0f ms of simulated time per step: %.0fx real time; wall: best %.0f steps/s)"
              % (env_id, e["steps_per_s"], 1e3 * e["sim_s_per_step"], e["real_time_factor"],
                 max(e["wall_steps_per_s"])))
    print("  ratio FlipWalker-v0 / Hopper-v5: %.2f" % r["ratio"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    result = measure(args.steps, args.repeats)
    if args.json:
        print(json.dumps(stamped(result)))
    else:
        report(result)
