"""Whether the twin's figures hold at a finer physics step: every paper target (experiments.targets.measure, the
report's calibration columns) on a profile's mean robot, seed 0, or with `--seeds N` the mean over drawn robots
0..N-1 (the fit's check), at each physics step asked, beside the finest.

The twin steps MuJoCo at sim.model.TIMESTEP (5 ms: four steps per 50 Hz gait tick, chosen for speed,
docs/performance.md). A figure that moves when the step shrinks is the integrator's, not the robot's; a fit
steered by it has fitted the integrator. Each step runs in its own process under FLIPWALKER_PHYSICS_STEP, as any
run at another step does (the legs' flexure keeps its own 1 ms, sim.model.FLEX_TIMESTEP). Prints, per step, each
figure and its ratio to the finest step's, the CPU seconds it took, and this machine's reference (a box resting
on a plane, benchmarks/twin.py). `--json` prints one object. A climb is a threshold (a swept push coasts over or
props short: docs/calibration.md), so one robot's climb can jump between steps where the drawn robots' mean does not.
"""

import argparse
import json
import os
import subprocess
import sys
import time

from twin import reference_step

STEPS_MS = (5.0, 2.5, 1.0, 0.5)


def one(calibration: str, role: str, seeds: int) -> dict:
    """The targets at this process's physics step: {"step_s", "cpu_s", "targets": {name: value}}, the mean robot's
    (seeds 0) or the mean over drawn robots 0..seeds-1 (None where any robot gives none)."""
    from flipwalker.experiments.harness import Conditions, under
    from flipwalker.experiments.targets import measure
    from flipwalker.sim.model import TIMESTEP
    from flipwalker.sim.profile import load

    start = time.process_time()
    with under(Conditions(seeds > 0, 0.0, load(calibration, any_step=True))):
        runs = [measure(seed, role) for seed in range(max(seeds, 1))]
    targets = {k: (None if any(r[k] is None for r in runs) else sum(r[k] for r in runs) / len(runs)) for k in runs[0]}
    return {"step_s": TIMESTEP, "cpu_s": time.process_time() - start, "targets": targets}


def at(step_s: float, calibration: str, role: str, seeds: int) -> dict:
    """one() in a fresh process stepping at `step_s`, so no model built at another step is reused."""
    from flipwalker.sim.model import STEP_VARIABLE

    out = subprocess.run([sys.executable, __file__, "--one", "--calibration", calibration, "--role", role,
                          "--seeds", str(seeds)],
                         capture_output=True, text=True, check=True, env={**os.environ, STEP_VARIABLE: repr(step_s)})
    return json.loads(out.stdout)


def ratios(runs: list) -> None:
    """Each run's figures over the finest step's (None where either is missing or the finest is 0)."""
    finest = min(runs, key=lambda r: r["step_s"])["targets"]
    for r in runs:
        r["ratio_to_finest"] = {k: (v / finest[k] if v is not None and finest.get(k) else None)
                                for k, v in r["targets"].items()}


def _lines(report: dict) -> list:
    runs = report["runs"]
    names = list(runs[0]["targets"])
    head = "%-16s" % "target" + "".join("%16s" % ("%g ms" % (1e3 * r["step_s"])) for r in runs)
    rows = [head]
    for n in names:
        cells = []
        for r in runs:
            v, q = r["targets"][n], r["ratio_to_finest"][n]
            cells.append("%16s" % ("-" if v is None else "%.4g (%s)" % (v, "-" if q is None else "%.2f" % q)))
        rows.append("%-16s" % n + "".join(cells))
    rows.append("%-16s" % "cpu s" + "".join("%16.1f" % r["cpu_s"] for r in runs))
    robots = f"drawn robots 0-{report['seeds'] - 1}, their mean" if report["seeds"] else "mean robot, seed 0"
    rows.append(f"profile {report['calibration']}, {robots}; (x.xx): over the finest step's figure; "
                f"this machine: a box resting on a plane steps in {report['box_step_us']:.2f} us (CPU)")
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", default=",".join("%g" % s for s in STEPS_MS),
                        help="physics steps to compare, ms, comma-separated (default: %(default)s)")
    parser.add_argument("--calibration", default="paper", help="profile name or file (default: %(default)s)")
    parser.add_argument("--role", default="all", help="targets: fit, held-out, all or names joined by '+'")
    parser.add_argument("--seeds", type=int, default=0,
                        help="mean over drawn robots 0..N-1 (sim.trials) instead of the mean robot (default: 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)  # internal: this process's step
    args = parser.parse_args()
    if args.one:
        print(json.dumps(one(args.calibration, args.role, args.seeds)))
        sys.exit(0)
    try:
        steps = [1e-3 * float(s) for s in args.steps.split(",")]
    except ValueError:
        parser.error("--steps: numbers of ms joined by commas, e.g. 5,1")
    from flipwalker.experiments.targets import role_error
    from flipwalker.sim.model import step_error

    if not steps:
        parser.error("--steps: at least one step")
    if not 0 <= args.seeds <= 1000:
        parser.error("--seeds: 0 (the mean robot) to 1000 drawn robots")
    for s in steps:
        if reason := step_error(s):
            parser.error(f"--steps: {1e3 * s:g} ms: {reason}")
    from flipwalker.sim.profile import load

    if role_error(args.role):
        parser.error("--role: " + role_error(args.role))
    try:
        load(args.calibration, any_step=True)
    except ValueError as e:
        parser.error(f"--calibration: {e}")
    from flipwalker.versions import versions

    report = {"calibration": args.calibration, "role": args.role, "seeds": args.seeds,
              "runs": [at(s, args.calibration, args.role, args.seeds) for s in steps], "box_step_us": 1e6 * reference_step(),
              "versions": versions()}
    ratios(report["runs"])
    print(json.dumps(report) if args.json else "\n".join(_lines(report)))
