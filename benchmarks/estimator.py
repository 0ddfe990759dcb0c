"""The configuration estimate (gait/estimator.py) against the twin's truth at every gait tick, while the robot
flip-walks: per terrain and model, the share of ticks right, a confusion matrix of poses, and the latency
from a true change to the estimate's.

The truth is read from the physics with the estimator's own thresholds, so a difference is the sensing's
(IMU noise and bias, the accelerometer's view of gravity while the segment moves) and the lag, not a
different definition: a segment faces up (down) when its z axis has a world-z share above 0.75 (below
-0.75), it is still when it turns slower than 0.35 rad/s; the robot is flat when both face up and are
still, stacked when one faces up, one down and both are still, else flipping; flat, the leading segment is
the one further along +x. A tick is right when the pose agrees, and the top of a stack and the lead of a
flat robot with it.

    .venv/bin/python benchmarks/estimator.py [--cycles 3] [--seeds 3] [--terrains floor,grass,rocks,marble]
                                             [--models L,S] [--json]
"""

import argparse
import json
import math
import statistics
import time

from flipwalker.gait.estimator import STILL_RATE, UP
from flipwalker.versions import stamped

GOAL_ACCURACY, GOAL_LATENCY_S = 0.995, 0.060  # issue 22
POSES = ("flat", "stacked", "flipping")


def truth(twin, bodies) -> tuple:
    """(pose, top, lead) of the twin from its physics (the module docstring's definitions)."""
    face, still = {}, {}
    for s, b in bodies.items():
        zz = float(twin.data.xmat[b][8])
        face[s] = "up" if zz > UP else "down" if zz < -UP else "edge"
        w = twin.data.cvel[b][:3]
        still[s] = math.sqrt(float(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])) < STILL_RATE
    if not (still["a"] and still["b"]) or "edge" in face.values() or (face["a"] == face["b"] == "down"):
        return ("flipping", None, None)
    if face["a"] == face["b"]:
        lead = "a" if twin.data.xpos[bodies["a"]][0] > twin.data.xpos[bodies["b"]][0] else "b"
        return ("flat", None, lead)
    return ("stacked", "a" if face["a"] == "down" else "b", None)


def estimate(estimator) -> tuple:
    """(pose, top, lead) of the estimator, each part only where the pose defines it: the top of a stack, the
    lead of a flat robot (mid-flip it keeps the top it had: that is memory, not a reading)."""
    c = estimator.config()
    return (c["pose"], c["top"] if c["pose"] == "stacked" else None, c["lead"] if c["pose"] == "flat" else None)


def walk(design, terrain, seed, cycles) -> list:
    """[(t, truth, estimate)] at every tick of `cycles` flip-walking cycles. The gait updates its estimate
    from the readings at the start of a tick, before the physics steps, and the hook reads the truth after
    it: so a tick's truth pairs with the next tick's estimate, which saw the same instant."""
    from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Run

    run = Run(design, terrain, seed)
    bodies = {s: run.twin.model.body(s).id for s in "ab"}
    ticks = []
    run.hook = lambda twin: ticks.append((twin.now(), truth(twin, bodies), estimate(run.sequencer.estimator)))
    for _ in range(4 * cycles):
        if run.command(STEP, timeout=STEP_TIMEOUT_S) != "done":
            break
    return [(t, seen, later) for (t, seen, _), (_, _, later) in zip(ticks, ticks[1:])]


def latencies(ticks) -> list:
    """Seconds from each true change to the first tick the estimate shows the new truth (changes the
    estimate never caught before the truth changed again are left out and counted apart)."""
    out, missed = [], 0
    for i in range(1, len(ticks)):
        if ticks[i][1] == ticks[i - 1][1]:
            continue
        for j in range(i, len(ticks)):
            if ticks[j][1] != ticks[i][1]:
                missed += 1
                break
            if ticks[j][2] == ticks[i][1]:
                out.append(ticks[j][0] - ticks[i][0])
                break
    return out, missed


def figures(ticks) -> dict:
    """Accuracy, the pose confusion matrix (truth -> estimate -> ticks) and the latencies of a set of ticks."""
    right = sum(t == e for _, t, e in ticks)
    confusion = {p: {q: sum(t[0] == p and e[0] == q for _, t, e in ticks) for q in POSES + ("unknown",)}
                 for p in POSES}
    lags, missed = latencies(ticks)
    return {"ticks": len(ticks), "accuracy": right / len(ticks) if ticks else 0.0, "confusion": confusion,
            "latency_median_s": statistics.median(lags) if lags else None,
            "latency_max_s": max(lags) if lags else None, "changes": len(lags) + missed, "changes_missed": missed}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--terrains", default="floor,grass,rocks,marble")
    parser.add_argument("--models", default="L,S")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    from flipwalker.design.params import PRESETS

    t0, results = time.perf_counter(), {}
    for model in args.models.split(","):
        for terrain in args.terrains.split(","):
            ticks = [tick for seed in range(args.seeds) for tick in walk(PRESETS[model], terrain, seed, args.cycles)]
            results[f"{model} {terrain}"] = figures(ticks)
    out = {"runs": results, "goal_accuracy": GOAL_ACCURACY, "goal_latency_s": GOAL_LATENCY_S,
           "cycles": args.cycles, "seeds": args.seeds, "wall_s": time.perf_counter() - t0}
    if args.json:
        print(json.dumps(stamped(out)))
        return
    print("configuration estimate against the twin's truth, every gait tick, %d cycles x %d seeds a run"
          % (args.cycles, args.seeds))
    for name, r in results.items():
        lag = "—" if r["latency_median_s"] is None else "%.0f / %.0f ms" % (1e3 * r["latency_median_s"],
                                                                           1e3 * r["latency_max_s"])
        print("  %-10s accuracy %.4f over %d ticks (goal %.3f); latency median / max %s over %d changes, "
              "%d not caught" % (name, r["accuracy"], r["ticks"], GOAL_ACCURACY, lag, r["changes"],
                                 r["changes_missed"]))
        wrong = {(p, q): n for p, row in r["confusion"].items() for q, n in row.items() if p != q and n}
        if wrong:
            print("    poses confused (truth -> estimate: ticks): "
                  + ", ".join(f"{p} -> {q}: {n}" for (p, q), n in sorted(wrong.items())))


if __name__ == "__main__":
    main()
