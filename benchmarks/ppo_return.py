"""PPO return: a short PPO run (stable-baselines3, one core) on FlipWalker-v0 and its mean return before and after.

examples/train_ppo.py's training and evaluation (its functions, not a copy): the untrained and the trained
policy each drive the same seeds deterministically, and the figures are the mean returns, their
difference, the speed along +x and the training's env steps per CPU second (CPU time: a shared machine
deschedules us). Machines differ about 2x, so that speed is also given at the reference machine's (a box
resting on a plane stepping in 3.3 us, as in twin.py): steps per CPU s x box_step_us / 3.3. Without torch
and stable-baselines3 (the `learn` extra) it prints one line saying so and exits 0, as firmware.py does
without node.

    .venv/bin/python benchmarks/ppo_return.py [--timesteps 10240] [--seed 0] [--episodes 3] [--json]
"""

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))

import train_ppo  # noqa: E402
from twin import REFERENCE_BOX_US, reference_step  # noqa: E402

from flipwalker.versions import stamped  # noqa: E402


def measure(timesteps=10240, seed=0, episodes=3):
    """The figures as a dict; train_ppo.Missing without torch."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    run = train_ppo.train(timesteps, seed, seeds=train_ppo.EVAL_SEEDS[:episodes])
    box = reference_step()
    before, after = run["before"]["mean_return"], run["after"]["mean_return"]
    cpu_rate = run["timesteps"] / run["train_cpu_s"]
    return {"timesteps": run["timesteps"], "seed": seed, "episodes": episodes, "return_before": before,
            "return_after": after, "return_gain": after - before, "speed_before_m_s": run["before"]["speed_m_s"],
            "speed_after_m_s": run["after"]["speed_m_s"], "train_wall_s": run["train_wall_s"],
            "train_cpu_s": run["train_cpu_s"], "steps_per_s": run["steps_per_s"],
            "steps_per_cpu_s": cpu_rate, "box_step_us": 1e6 * box,
            "steps_per_cpu_s_at_reference": cpu_rate * 1e6 * box / REFERENCE_BOX_US,
            "learn_versions": run["learn_versions"]}


def report(r):
    print("PPO return on FlipWalker-v0, %d timesteps, seed %d, one core, mean of %d fixed-seed episodes"
          % (r["timesteps"], r["seed"], r["episodes"]))
    print("  untrained %.3f -> trained %.3f (%+.3f); speed along +x %.3f -> %.3f m/s"
          % (r["return_before"], r["return_after"], r["return_gain"], r["speed_before_m_s"], r["speed_after_m_s"]))
    print("  training: %.0f s wall, %.0f s CPU: %.0f env steps per CPU s"
          % (r["train_wall_s"], r["train_cpu_s"], r["steps_per_cpu_s"]))
    print("this machine: a box resting on a plane steps in %.2f us (CPU)" % r["box_step_us"])
    print("  training speed x box step / %.1f us: %.0f env steps per CPU s"
          % (REFERENCE_BOX_US, r["steps_per_cpu_s_at_reference"]))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=train_ppo.positive, default=10240)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=3, choices=range(1, len(train_ppo.EVAL_SEEDS) + 1),
                        metavar="1-%d" % len(train_ppo.EVAL_SEEDS))
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    try:
        result = measure(args.timesteps, args.seed, args.episodes)
    except train_ppo.Missing as e:
        reason = "PPO return: not measured: " + str(e)
        print(json.dumps(stamped({"measured": False, "reason": reason})) if args.json else reason)
        sys.exit(0)
    if args.json:
        print(json.dumps(stamped({"measured": True, **result})))
    else:
        report(result)
