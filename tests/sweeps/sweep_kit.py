"""What the sweep tests share: tiny sweeps (1-cycle walks of Model S (about 40 ms each, a Run build included), row comparison, Ctrl-C and a killed worker."""

import multiprocessing
import os
import signal

from flipwalker.design.params import MODEL_S
from flipwalker.sweeps import Sweep


def tiny(n_legs=2, seeds=3, **extra):
    """A 1-cycle walk of Model S over n_legs leg lengths (and one invalid one) times `seeds` seeds."""
    # inside the legs Model S walks on (0.110-0.125 m with either flip timing; 0.13 only with the fixed 0.25 s
    # wait, 0.135 with neither), and 20 mm: shorter than its mount, invalid
    legs = [round(0.110 + 0.005 * i, 3) for i in range(n_legs)] + [0.02]
    return Sweep("walk", MODEL_S, {"leg_length": legs, "cycles": [1], **extra}, tuple(range(seeds)))


def comparable(rows):
    """Rows without their wall time: what the same seeds must give again, by key."""
    return {r["key"]: {k: v for k, v in r.items() if k != "wall_s"} for r in rows}


def pool_workers():
    """This process's local worker processes (not a Dask cluster's)."""
    return [p for p in multiprocessing.active_children() if "Dask" not in p.name]


class Interrupt:
    """A progress callback that raises KeyboardInterrupt (Ctrl-C) once `after` rows are written."""

    def __init__(self, after):
        self.after, self.start = after, None

    def __call__(self, done, total):
        if self.start is None:
            self.start = done
        elif done - self.start >= self.after:
            raise KeyboardInterrupt


class KillOne:
    """A progress callback that SIGKILLs one worker (pids() names them) as the first run's row comes back
    (after the 3 invalid points' rows of `tiny`, which no worker runs)."""

    def __init__(self, pids, after=3 + 1):
        self.pids, self.after, self.killed = pids, after, None

    def __call__(self, done, total):
        if self.killed is None and done >= self.after:
            pid = self.pids()[0]
            os.kill(pid, signal.SIGKILL)
            self.killed = pid
