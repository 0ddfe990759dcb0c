"""`flipwalker calibrate`'s cost: one profile's fit targets and held-out targets measured in this process, and
a fit end to end (`--trials` profiles on `--workers` local processes, no held-out check), with the 60-trial
fit projected from it. Seconds are wall time; each is also given at the reference machine's speed (a box
resting on a plane stepping in 3.3 us: seconds x 3.3 / this machine's box step).

    .venv/bin/python benchmarks/calibrate.py [--trials 8] [--workers 2] [--held-out] [--json]
"""

import argparse
import json
import time

from twin import REFERENCE_BOX_US, reference_step

from flipwalker.versions import stamped

ISSUE_BOUND_S = 30 * 60  # issue 19: --trials 60 --workers 2 in under 30 minutes on 2 cores


def seconds(work) -> float:
    t0 = time.perf_counter()
    work()
    return time.perf_counter() - t0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--held-out", action="store_true", help="also time one seed of the held-out targets")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()

    from flipwalker.calibration import fit, goals
    from flipwalker.experiments.targets import measure

    goal = goals("paper")
    measure(0, "fit")  # imports and the first models compiled before the clock starts
    figures = {"fit_targets_s": seconds(lambda: measure(0, "fit"))}
    if args.held_out:
        figures["held_out_targets_s"] = seconds(lambda: measure(0, "held-out"))
    fit_s = seconds(lambda: fit(goal, trials=args.trials, workers=args.workers, check_seeds=0))
    box = reference_step()
    scale = 1e6 * box / REFERENCE_BOX_US
    figures.update(fit_s=fit_s, trials=args.trials, workers=args.workers, projected_60_s=60 * fit_s / args.trials,
                   box_step_us=1e6 * box, issue_bound_s=ISSUE_BOUND_S)
    figures.update({k.replace("_s", "_at_reference_s"): v / scale for k, v in list(figures.items())
                    if k.endswith("_s") and k != "issue_bound_s"})
    if args.json:
        print(json.dumps(stamped(figures)))
        return
    print("one profile's fit targets, one process: %.2f s" % figures["fit_targets_s"])
    if args.held_out:
        print("one seed of the held-out targets, one process: %.2f s" % figures["held_out_targets_s"])
    print("fit of %d trials on %d workers: %.1f s (%.1f trials/min)" % (args.trials, args.workers, fit_s,
                                                                         60 * args.trials / fit_s))
    print("projected 60-trial fit: %.0f s (issue 19's bound: %d s)" % (figures["projected_60_s"], ISSUE_BOUND_S))
    print("this machine: a box resting on a plane steps in %.2f us; at %.1f us the 60-trial fit takes %.0f s"
          % (1e6 * box, REFERENCE_BOX_US, figures["projected_60_at_reference_s"]))


if __name__ == "__main__":
    main()
