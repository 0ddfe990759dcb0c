"""The report's twin runs as independent jobs, spread over the machine's cores.

Every job is seeded and builds its own twins, so where it runs changes no number: a pool of spawned
processes gives the same report as one process (tests/report holds the committed doc to it), in about half
the time on 2 cores. Each worker runs under the parent's experiments.harness Conditions (a calibration
profile, the spread), and its progress comes back through a queue to the parent's bar.
"""

from __future__ import annotations

import os
import signal
import threading
import time


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def run_jobs(jobs: dict, progress=None, workers: int | None = None) -> tuple[dict, dict]:
    """({key: fn(*args, progress)}, {key: its wall seconds}) for jobs {key: (fn, *args)}, in the order given
    (put the longest first: a pool starts them so). workers: processes (None: every core; 1: this one).
    Ctrl-C (or a job's error) ends the pool's processes at once and goes on up."""
    workers = min(len(jobs), workers or cores())
    if workers <= 1:
        done = {key: _timed(job[0], job[1:], progress) for key, job in jobs.items()}
        return {k: v[0] for k, v in done.items()}, {k: v[1] for k, v in done.items()}
    import multiprocessing

    from flipwalker.experiments.harness import conditions

    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no fork of the parent's threads
    queue = context.SimpleQueue() if progress is not None else None
    relay = threading.Thread(target=_relay, args=(queue, progress), daemon=True) if queue is not None else None
    if relay is not None:
        relay.start()
    pool = context.Pool(workers, initializer=_start, initargs=(queue, conditions()))
    try:
        pending = {key: pool.apply_async(_worker, (job[0], job[1:])) for key, job in jobs.items()}
        done = {key: result.get() for key, result in pending.items()}
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()
        if relay is not None:
            queue.put(None)
            relay.join(timeout=5.0)
    return {k: v[0] for k, v in done.items()}, {k: v[1] for k, v in done.items()}


def _timed(fn, args, progress):
    t = time.perf_counter()
    return fn(*args, progress), time.perf_counter() - t


_ours = {}  # a pool process's: the parent's progress queue and Conditions


def _start(queue, now):
    """A pool process begins: Ctrl-C is the parent's to answer (it ends the pool), so no traceback here."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _ours.update(queue=queue, now=now)


def _worker(fn, args):
    """One job in a pool's process, under the parent's Conditions, its progress sent to the parent."""
    from flipwalker.experiments.harness import under

    queue = _ours["queue"]
    with under(_ours["now"]):
        return _timed(fn, args, None if queue is None else (lambda label, done, total: queue.put((label, done, total))))


def _relay(queue, progress):
    """The workers' progress calls, made in the parent, until None."""
    while (item := queue.get()) is not None:
        progress(*item)
