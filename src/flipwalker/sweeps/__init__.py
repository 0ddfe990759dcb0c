"""Floor 5: sweeps of the twin over a design space, any experiment, seeded, resumable, to Parquet.

A sweep (points.Sweep) runs one registered experiment (experiments.registry: walk, drive, cot, climb, step,
gap, terrain and any registered since) over the product of its params' values (Design fields or experiment
options, SI) times its seeds. Each point is one seeded run and one Parquet row (store.Store: every input, every measured
output, the outcome, wall time and the package version; an invalid design is a row with the reason). The
points spread over local worker processes or a Dask cluster (engines); rows are written as they finish,
so an interrupted sweep keeps them and a rerun into the same folder runs only what is missing. The same
seeds give the same rows whatever the engine or the number of workers (all but wall time).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from flipwalker.experiments.registry import EXPERIMENTS
from flipwalker.experiments.spec import Experiment, Measure, Option
from flipwalker.sweeps import engines
from flipwalker.sweeps.catalog import run_point
from flipwalker.sweeps.engines import EngineError, cores
from flipwalker.sweeps.points import MAX_POINTS, Point, Sweep
from flipwalker.sweeps.store import Store, StoreError

__all__ = ["EXPERIMENTS", "MAX_POINTS", "EngineError", "Experiment", "Measure", "Option", "Point", "Result",
           "Store", "StoreError", "Sweep", "cores", "run", "run_point"]


@dataclass
class Result:
    """rows: every point's row in point order (lost points left out); ran: points run now; kept: points
    the folder already had; lost: points whose worker died engines.MAX_DEATHS times (rerun to try again);
    damaged: rows in the folder that did not read back, set aside (store.DAMAGED) and run again."""

    rows: list
    ran: int
    kept: int
    lost: list
    damaged: int = 0


def run(sweep: Sweep, folder: Path, workers: int | None = None, scheduler: str | None = None, client=None,
        progress=None) -> Result:
    """Run the points of `sweep` that `folder` lacks and return all its rows.

    Engine: local processes (`workers`, default the CPUs; 1: this process), or Dask where `scheduler`
    ("local" or an address) or a distributed `client` is given. progress(done, total) as points finish
    (done counts the rows the folder already had).
    """
    store = Store(folder, sweep.experiment, sweep.conditions)
    points = list({p.key: p for p in sweep.points()}.values())  # a value given twice is one point
    damaged = store.set_aside_damaged()
    have = store.keys()
    todo = [p for p in points if p.key not in have]
    kept, written = len(points) - len(todo), set()

    def on_row(row):
        if row["key"] in written:  # an engine that ran a point twice: the first row stands
            return
        store.write(row)
        written.add(row["key"])
        if progress is not None:
            progress(kept + len(written), len(points))

    if progress is not None:
        progress(kept, len(points))
    engines.in_process([p for p in todo if p.reason is not None], on_row)  # invalid: a row, no run
    valid = [p for p in todo if p.reason is None]
    if not valid:
        lost = []
    elif client is not None or scheduler is not None:
        lost = engines.dask(valid, on_row, scheduler, workers, client=client)
    else:
        lost = engines.local(valid, on_row, workers)
    return Result(store.read([p.key for p in points]), len(written), kept, lost, damaged)
