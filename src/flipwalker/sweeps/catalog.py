"""A sweep's rows: one point of a registered experiment (flipwalker.experiments.registry: its options, typed
outputs and run) on one design, as one Parquet row with its bookkeeping.

`run_point` is what a worker executes, in a local process or on a Dask worker: one seeded run of one
experiment on one design, returned as one row.
"""

from __future__ import annotations

import time
from dataclasses import fields

from flipwalker.design.params import Design
from flipwalker.experiments.registry import EXPERIMENTS

ROW_FIELDS = ("key", "experiment", "model")  # first columns; then the design, the options, the seed, the
# outputs, and the row's bookkeeping (STATUS_FIELDS)
STATUS_FIELDS = (("status", "string"), ("outcome", "string"), ("reason", "string"), ("wall_s", "float64"),
                 ("version", "string"))
STATUSES = ("ok", "invalid", "diverged")  # ran to its outcome; not a valid design (reason); physics diverged
DESIGN_FIELDS = tuple(f.name for f in fields(Design) if f.name not in ("name", "trial"))  # SI columns


def version() -> str:
    from flipwalker import __version__

    return __version__


def row(point, outputs: dict | None, status: str, outcome=None, reason=None, wall_s=0.0) -> dict:
    """One Parquet row: the point's inputs, the experiment's outputs (None where it did not run), bookkeeping."""
    experiment = EXPERIMENTS[point.experiment]
    out = dict(point.inputs)
    out.update({c: None if outputs is None else outputs.get(c) for c, _ in experiment.outputs})
    out.update(status=status, outcome=outcome, reason=reason, wall_s=wall_s, version=version())
    return out


def run_point(point) -> dict:
    """Run one point (a worker's job): its experiment, seeded, on its design; a diverged twin is a row too."""
    from flipwalker import experiments  # noqa: F401 -- imported (MuJoCo too) before the clock starts
    from flipwalker.sim import SimulationError

    if point.reason is not None:
        return row(point, None, "invalid", reason=point.reason)
    from flipwalker.experiments.harness import Conditions, under

    options = {o.column: point.inputs[o.column] for o in EXPERIMENTS[point.experiment].options}
    held = point.conditions or {}
    t0 = time.perf_counter()
    try:
        with under(Conditions(spread=held.get("spread", False), profile=held.get("calibration"))):
            result = EXPERIMENTS[point.experiment].run(point.design, options, point.inputs["seed"])
    except SimulationError as e:
        return row(point, None, "diverged", reason=str(e), wall_s=time.perf_counter() - t0)
    return row(point, result.outputs, "ok", outcome=result.outcome, wall_s=time.perf_counter() - t0)


def run_points(points) -> list:
    """Run several points, one after the other (a Dask task): their rows. The worker's thread keeps a Twin
    between points of one design (seeds run innermost), across its tasks too."""
    from flipwalker.experiments.harness import keep_twins

    keep_twins()
    return [run_point(p) for p in points]
