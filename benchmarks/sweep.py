"""Sweep throughput: seeded runs per second with 1 and 2 workers, on local processes and on Dask (a
LocalCluster over TLS on 127.0.0.1), and the scaling ratio 2 / 1 workers (target >= 1.8x on 2 cores).

The work is `flipwalker sweep walk` of Model S, `--cycles` cycles, over `--points` seeds (points of equal
cost), written as Parquet rows to a fresh folder. runs/s is the steady state: the rows after each worker's
first (which pays for the worker's start and its imports), over the time they took; end-to-end runs/s
(process or cluster start included) is printed beside it. Best of `--repeats`, the configurations
interleaved. The mean wall time of one run shows how much the workers slow each other down (two
processes on two cores share caches, memory bandwidth and the machine's other jobs). Beside each figure:
the cores the machine's other jobs kept busy meanwhile (/proc/stat's busy time less this benchmark's own
CPU time, its workers' included), and the machine's own ceiling: how much more two processes running
the same walks in a plain loop (no engine, no rows) get done than one, before and after. Last, the machine's speed: a box resting on a plane
(benchmarks/twin.py). `--json` prints the figures as one object.
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from twin import reference_step

from flipwalker import sweeps
from flipwalker.design.params import MODEL_S
from flipwalker.versions import stamped

TARGET_SCALING = 1.8


def _busy_s() -> float:
    """CPU seconds the whole machine has been busy (all cores), from /proc/stat; 0 where there is none."""
    try:
        with open("/proc/stat") as f:
            user, nice, system, idle, iowait, irq, softirq, steal = (int(x) for x in f.readline().split()[1:9])
    except OSError:
        return 0.0
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _own_s() -> float:
    """CPU seconds of this process and its finished children (the workers, once they have exited)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class Others:
    """How many cores the machine's other jobs kept busy while this block ran."""

    def __enter__(self):
        self.t0, self.busy0, self.own0 = time.perf_counter(), _busy_s(), _own_s()
        return self

    def __exit__(self, *exc):
        wall = time.perf_counter() - self.t0
        self.cores = max(0.0, (_busy_s() - self.busy0) - (_own_s() - self.own0)) / wall if wall > 0 else 0.0


def _bare(n: int, cycles: int, barrier, out) -> None:
    """n of the benchmark's runs in a plain loop, no engine around them, once every process is warm (and
    its Twin kept, as a sweep worker keeps it)."""
    from flipwalker.experiments import run_flip
    from flipwalker.experiments.harness import keep_twins

    keep_twins()
    run_flip(MODEL_S, cycles=cycles, seed=n)  # imported and warm
    barrier.wait()
    t = time.perf_counter()
    for seed in range(n):
        run_flip(MODEL_S, cycles=cycles, seed=seed)
    out.put(time.perf_counter() - t)


def bare(processes: int, n: int, cycles: int) -> float:
    """Seconds until `processes` processes have each run n runs side by side."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    barrier, out = ctx.Barrier(processes), ctx.Queue()
    workers = [ctx.Process(target=_bare, args=(n, cycles, barrier, out)) for _ in range(processes)]
    for w in workers:
        w.start()
    times = [out.get(timeout=600) for _ in workers]
    for w in workers:
        w.join()
    return max(times)


def ceiling(n: int, cycles: int) -> float:
    """The machine's own scaling for this work: how much more 2 processes running n runs each get done than
    1 process running n (no engine, no rows: what two workers could reach at best here and now)."""
    return 2 * bare(1, n, cycles) / bare(2, n, cycles)


def once(engine: str, workers: int, points: int, cycles: int) -> dict:
    """One sweep in a fresh folder: steady and end-to-end runs/s, the mean wall time of one run."""
    sweep = sweeps.Sweep("walk", MODEL_S, {"cycles": [cycles]}, tuple(range(points)))
    stamps = []
    with tempfile.TemporaryDirectory() as folder, Others() as others:
        t0 = time.perf_counter()
        result = sweeps.run(sweep, Path(folder) / "rows", workers=workers,
                            scheduler="local" if engine == "dask" else None,
                            progress=lambda done, total: stamps.append(time.perf_counter()))
        end = time.perf_counter()
    stamps = stamps[1:]  # the first call reports the rows already there (none)
    assert len(stamps) == points and all(r["status"] == "ok" for r in result.rows), "a run failed"
    warm = stamps[workers - 1]  # by then each worker has (most likely) finished its first run
    steady = (points - workers) / (stamps[-1] - warm) if points > workers and stamps[-1] > warm else None
    return {"steady_runs_per_s": steady, "end_to_end_runs_per_s": points / (end - t0),
            "run_wall_ms": 1e3 * sum(r["wall_s"] for r in result.rows) / points, "other_jobs_cores": others.cores}


def measure(points=60, cycles=2, repeats=2, engines=("local", "dask"), bare_runs=20) -> dict:
    configs = [(e, w) for e in engines for w in (1, 2)]
    machine = ceiling(bare_runs, cycles)
    best = {}
    for _ in range(repeats):
        for engine, workers in configs:
            r = once(engine, workers, points, cycles)
            key = f"{engine}_{workers}"
            if key not in best or (r["steady_runs_per_s"] or 0) > (best[key]["steady_runs_per_s"] or 0):
                best[key] = r
    scaling = {e: best[f"{e}_2"]["steady_runs_per_s"] / best[f"{e}_1"]["steady_runs_per_s"]
               for e in engines if best[f"{e}_1"]["steady_runs_per_s"] and best[f"{e}_2"]["steady_runs_per_s"]}
    return {"experiment": "walk", "model": "S", "cycles": cycles, "points": points, "repeats": repeats,
            "cores": sweeps.cores(), "load_average_1min": os.getloadavg()[0], "runs": best, "scaling": scaling,
            "machine_ceiling": [machine, ceiling(bare_runs, cycles)],
            "target_scaling": TARGET_SCALING, "box_step_us": 1e6 * reference_step()}


def _f(x, spec):
    return "—" if x is None else format(x, spec)


def report(r):
    print("sweep throughput: walk, Model S, %d cycles, %d seeded points, best of %d, %d cores (load %.2f)"
          % (r["cycles"], r["points"], r["repeats"], r["cores"], r["load_average_1min"]))
    row = "  %-6s %7s %8s %19s %16s %17s"
    print(row % ("engine", "workers", "runs/s", "end-to-end runs/s", "ms a run (wall)", "other jobs, cores"))
    for key, v in r["runs"].items():
        engine, workers = key.split("_")
        print(row % (engine, workers, _f(v["steady_runs_per_s"], ".2f"), _f(v["end_to_end_runs_per_s"], ".2f"),
                     _f(v["run_wall_ms"], ".1f"), _f(v["other_jobs_cores"], ".2f")))
    for engine, ratio in r["scaling"].items():
        print("  scaling 2 / 1 workers, %s: %.2fx (target >= %.1fx)" % (engine, ratio, r["target_scaling"]))
    print("  the machine's own ceiling, before / after: 2 processes running the same walks in a plain loop do "
          "%.2fx / %.2fx the work of 1" % tuple(r["machine_ceiling"]))
    print("this machine: a box resting on a plane steps in %.2f us (CPU)" % r["box_step_us"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=60)
    parser.add_argument("--cycles", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--bare-runs", type=int, default=20, help="runs per process of the machine's ceiling")
    parser.add_argument("--engines", default="local,dask", help="local, dask or both (comma-separated)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    result = measure(args.points, args.cycles, args.repeats, tuple(args.engines.split(",")), args.bare_runs)
    if args.json:
        print(json.dumps(stamped(result)))
    else:
        report(result)
