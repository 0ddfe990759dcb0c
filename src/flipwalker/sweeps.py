"""Floor 5: sweeps of the twin over a design space, one process per design point.

`climb_sweep` measures the twin's climbing height (flipwalker.experiments.measured_climbing_height) for every (d, L)
of a grid around a base design, beside eq. (3)'s h for the same point: Fig. 3(b)'s surface, checked by
physics. Each point is an independent seeded run, so the points spread over worker processes
(concurrent.futures); the results come back in grid order whatever order the workers finish in.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed

from flipwalker.design.params import Design, DesignError

SCAN, RESOLUTION = 0.01, 0.002  # m: ledge steps and bisection of each point's climbing search


def _climb_point(base: Design, offset: float, leg: float, seed: int) -> dict:
    """One design point: eq. (3)'s h and the twin's, or why the point is not a valid design."""
    from flipwalker import experiments
    from flipwalker.design.climbing import climbing_height

    point = {"servo_offset_m": offset, "leg_length_m": leg}
    try:
        design = base.with_(name=f"{base.name} d={1e3 * offset:g} L={1e3 * leg:g}", servo_offset=offset,
                            leg_length=leg, trial=None)
    except DesignError as e:
        return {**point, "error": str(e), "model_h_m": None, "twin_h_m": None, "failure": None, "runs": 0}
    found = experiments.measured_climbing_height(design, seed, SCAN, RESOLUTION)
    return {**point, "error": None, "model_h_m": climbing_height(design), "twin_h_m": found["climb_height_m"],
            "failure": found["failure"], "runs": len(found["runs"])}


def climb_sweep(base: Design, offsets, legs, seed: int = 0, workers: int | None = None, progress=None) -> list:
    """The twin's climbing height over offsets x legs (m), beside eq. (3); rows in grid order (offset-major).

    workers: processes (default: the CPUs this process may use; 1 runs in this process). progress(done,
    total) after each point.
    """
    grid = [(d, leg) for d in offsets for leg in legs]
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    rows = [None] * len(grid)
    if workers <= 1:
        for i, (d, leg) in enumerate(grid):
            rows[i] = _climb_point(base, d, leg, seed)
            if progress is not None:
                progress(i + 1, len(grid))
        return rows
    spawn = multiprocessing.get_context("spawn")  # a fresh interpreter: no MuJoCo or GL state forked
    with ProcessPoolExecutor(max_workers=min(workers, len(grid)), mp_context=spawn,
                             initializer=_leave_ctrl_c_to_the_parent) as pool:
        futures = {pool.submit(_climb_point, base, d, leg, seed): i for i, (d, leg) in enumerate(grid)}
        try:
            for done, future in enumerate(as_completed(futures), 1):
                rows[futures[future]] = future.result()
                if progress is not None:
                    progress(done, len(grid))
        except BaseException:  # Ctrl-C or a failed point: do not run the rest of the grid first
            pool.shutdown(cancel_futures=True)
            raise
    return rows


def _leave_ctrl_c_to_the_parent():
    """Workers ignore SIGINT: Ctrl-C stops the sweep once, in the parent, not with a traceback per worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
