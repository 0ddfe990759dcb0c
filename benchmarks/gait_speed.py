"""The fastest stable flip-walking cycle: when a flip counts as landed, against speed and reliability.

Either after a fixed settle time (how long the robot must lie still: `settle_time`, 0.25 s, chosen for a
real robot's vibrations) or automatically, as soon as both IMUs read quiet for `landed_quiet` s (the
estimator's quiet_for; the fixed settle time stays the longest wait). For each: ten seeded 4-cycle walks
of Model L on the floor (speed in BL/s, seconds per cycle, failed flips) and ten on rough ground (river
rocks and marble stones, seeds 0-4 each: how many complete).

    .venv/bin/python benchmarks/gait_speed.py [--settle 0.25 0.1 0.04] [--quiet 0.04 0.08] [--json]
"""

import argparse
import json

from flipwalker import experiments
from flipwalker.design.params import MODEL_L
from flipwalker.versions import stamped


def measure(settle, quiet=None):
    gait = {"settle_time": settle, "landed_quiet": quiet}
    floor = [experiments.run_flip(MODEL_L, cycles=4, seed=seed, gait=gait) for seed in range(10)]
    rough = [experiments.run_flip(MODEL_L, cycles=4, seed=seed, terrain=t, gait=gait)
             for t in ("rocks", "marble") for seed in range(5)]
    done = [r for r in floor if r.outcome == "done"]
    return {"settle_s": settle, "landed_quiet_s": quiet, "floor_done": len(done), "floor_runs": len(floor),
            "flips_failed": sum(r.flips_failed for r in floor),
            "speed_bl_per_s": min(r.speed_bl_per_s for r in done) if done else None,
            "s_per_cycle": max(r.sim_seconds / 4 for r in done) if done else None,
            "rough_done": sum(r.outcome == "done" for r in rough), "rough_runs": len(rough)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settle", type=float, nargs="+", default=[0.25, 0.1, 0.04], help="fixed settle times, s")
    parser.add_argument("--quiet", type=float, nargs="+", default=[0.04, 0.08],
                        help="automatic timing: quiet IMUs for this long, s (the settle time 0.25 s at most)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    rows = [measure(s) for s in args.settle] + [measure(0.25, q) for q in args.quiet]
    if args.json:
        print(json.dumps(stamped({"rows": rows})))
        return
    print("Model L, 4 cycles; floor: seeds 0-9 (slowest of them); rough: rocks and marble, seeds 0-4")
    for r in rows:
        speed = "—" if r["speed_bl_per_s"] is None else "%.3f BL/s, %.2f s per cycle" % (r["speed_bl_per_s"], r["s_per_cycle"])
        when = "settle %.2f s" % r["settle_s"] if r["landed_quiet_s"] is None else \
            "quiet IMUs %.2f s" % r["landed_quiet_s"]
        print("  %s: floor %d/%d done, %d flips failed, %s; rough %d/%d done"
              % (when, r["floor_done"], r["floor_runs"], r["flips_failed"], speed, r["rough_done"],
                 r["rough_runs"]))
    stable = [r for r in rows if r["floor_done"] == r["floor_runs"] and not r["flips_failed"]]
    if stable:
        best = min(stable, key=lambda r: r["s_per_cycle"])
        print("fastest stable cycle on the floor: settle %.2f s, quiet %s, %.3f BL/s (target >= 0.2)"
              % (best["settle_s"], best["landed_quiet_s"], best["speed_bl_per_s"]))


if __name__ == "__main__":
    main()
