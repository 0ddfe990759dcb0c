"""Where a sweep's points run: in this process, in local worker processes, or on Dask.

Every engine calls `on_row(row)` in this process as each point finishes, in whatever order they finish,
and returns the points it lost (their worker died `MAX_DEATHS` times while running them). A worker that
dies mid-sweep loses nothing else: the points it was running go to another worker, once each.

- `local`: `workers` processes (concurrent.futures), spawned fresh so no MuJoCo or GL state is forked;
  at most two points per worker in flight (one running, one waiting: no worker waits on this process
  writing a row), so a dead worker's points are known and rerun.
- `dask`: a Dask distributed cluster, `scheduler` "local" (a LocalCluster of `workers` processes, TLS on
  127.0.0.1 with a certificate made for it, for this sweep only) or the address of a running scheduler
  (tcp://HOST:8786; tls:// with the certificates in Dask's own config, distributed.comm.tls). Dask reruns a
  dead worker's tasks itself (distributed.scheduler.allowed-failures, 3 by default).

Workers ignore SIGINT: Ctrl-C stops the sweep once, in this process, not with a traceback per worker.
Each engine keeps one Twin per design between its points (experiments.harness.keep_twins): seeds run
innermost, and a kept Twin rewound runs as a new one would.
"""

from __future__ import annotations

import collections
import hashlib
import logging
import math
import os
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from flipwalker.sweeps.catalog import run_point, run_points

MAX_DEATHS = 3  # a point whose worker died this often is lost (as Dask's allowed-failures)
CONNECT_S = 5.0  # how long to wait for a Dask scheduler to answer
TASK_S, MAX_BATCH = 0.25, 16  # a Dask task runs points for about this long, at most this many
LOCAL_WORKERS = {  # a LocalCluster's: no statistical profiler taking the running point's stack every 10 ms
    "distributed.worker.profile.enabled": False,  # (under the GIL, beside the run), and the event loops'
    "distributed.admin.tick.interval": "1s",  # own health check, system monitor and memory monitor wake
    "distributed.admin.system-monitor.interval": "5s",  # 10-50 times less often than by default
    "distributed.worker.memory.monitor-interval": "1s",
    # Nobody else's: TLS with a certificate made for this cluster (Security.temporary), so another local user
    # cannot join it and run code in its workers; no dashboard and no HTTP routes (a scheduler always listens
    # for HTTP: here on a free loopback port, not 8787, and it serves nothing)
    "distributed.scheduler.http.routes": [],
}


class EngineError(RuntimeError):
    """An engine could not start, or could not reach its scheduler (the message is one line)."""


def cores() -> int:
    """The CPUs this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def in_process(points, on_row) -> list:
    from flipwalker.experiments.harness import reusing_twins

    with reusing_twins():
        for point in points:
            on_row(run_point(point))
    return []


def local(points, on_row, workers: int | None = None) -> list:
    """Run points in `workers` spawned processes (default: the CPUs; 1 runs them in this process)."""
    import multiprocessing

    workers = workers or cores()
    if workers <= 1:
        return in_process(points, on_row)
    todo, deaths, lost = collections.deque(points), collections.Counter(), []
    spawn = multiprocessing.get_context("spawn")  # a fresh interpreter: no MuJoCo or GL state forked
    while todo:  # one pass per pool: a pool ends when its work is done or a worker of it died
        pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=spawn,
                                   initializer=_start_worker)
        running = {}

        def feed():
            while todo and len(running) < 2 * workers:  # one running and one waiting per worker
                point = todo.popleft()
                running[pool.submit(run_point, point)] = point

        try:
            while todo or running:
                feed()
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                rows, broken = [], False
                for future in finished:
                    if isinstance(future.exception(), BrokenProcessPool):
                        broken = True
                        continue
                    rows.append(future.result())
                    del running[future]
                if not broken:
                    feed()  # before the rows are written: no worker waits on this process
                for row in rows:
                    on_row(row)
                if broken:  # a worker died: each point still in flight may have been its one
                    for point in running.values():
                        deaths[point.key] += 1
                        (lost.append if deaths[point.key] >= MAX_DEATHS else todo.appendleft)(point)
                    break
        except BaseException:  # Ctrl-C or a failed point: stop now, not after the running points
            _stop(pool)
            raise
        pool.shutdown(wait=True, cancel_futures=True)
    return lost


def _stop(pool) -> None:
    """End a pool's workers at once (they ignore SIGINT, and a point may run for minutes)."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        if process.is_alive():
            process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


def _leave_ctrl_c_to_the_parent():
    """Workers ignore SIGINT: Ctrl-C stops the sweep once, in the parent, not with a traceback per worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _start_worker():
    """A local worker process: Ctrl-C left to the parent, and a Twin kept between points of one design."""
    from flipwalker.experiments.harness import keep_twins

    _leave_ctrl_c_to_the_parent()
    keep_twins()


def dask_setup(worker=None):
    """A Dask worker preload (LocalCluster's): leave Ctrl-C to the process that started the cluster."""
    try:
        _leave_ctrl_c_to_the_parent()
    except ValueError:  # not the main thread: nothing to do
        pass


def connect(scheduler: str, workers: int | None = None):
    """(client, cluster or None): a LocalCluster for "local", else a client of the scheduler at that address;
    EngineError in one line if it cannot be had within CONNECT_S (a cluster: its start)."""
    from distributed import Client, LocalCluster

    if scheduler == "local":
        import dask

        from distributed.security import Security

        try:
            with dask.config.set(LOCAL_WORKERS):
                cluster = LocalCluster(n_workers=workers or cores(), threads_per_worker=1, processes=True,
                                       host="127.0.0.1", protocol="tls", security=Security.temporary(),
                                       dashboard_address="127.0.0.1:0", scheduler_kwargs={"dashboard": False},
                                       silence_logs=logging.ERROR, preload=[__name__])
        except Exception as e:  # noqa: BLE001 -- a cluster that cannot start is one line, whatever the cause
            raise EngineError(f"cannot start a local Dask cluster: {type(e).__name__}: {e}") from e
        return Client(cluster), cluster
    if "://" not in scheduler:
        scheduler = "tcp://" + scheduler
    _reach(scheduler)
    try:
        return Client(scheduler, timeout=CONNECT_S), None
    except (OSError, TimeoutError) as e:  # it answered the handshake a moment ago: gone since
        raise EngineError(f"cannot reach the Dask scheduler at {scheduler} within {CONNECT_S:g} s "
                          f"({_first_line(e)})") from None


def _first_line(e: BaseException) -> str:
    return f"{type(e).__name__}: {str(e).splitlines()[0] if str(e).strip() else 'no answer'}"


def _reach(address: str) -> None:
    """EngineError in one line unless a Dask scheduler answers at `address` within CONNECT_S: a TCP connection,
    then Dask's own handshake under a deadline. Client's timeout does not bound the handshake (an HTTP server
    on the port held it for minutes), and a reply that is not Dask's reads as a frame of exabytes (MemoryError)."""
    import asyncio
    import socket
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm import connect as handshake
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        protocol, location = parse_address(address)
        host, port = parse_host_port(location, 8786)
    except ValueError as e:
        raise EngineError(f"{address!r} is not a Dask scheduler's address, tcp://HOST:PORT ({e})") from None
    if protocol in ("tcp", "tls"):
        try:
            socket.create_connection((host, port), timeout=CONNECT_S).close()
        except (OSError, OverflowError) as e:  # OverflowError: a port past 65535
            raise EngineError(f"cannot reach the Dask scheduler at {address} within {CONNECT_S:g} s "
                              f"({_first_line(e)})") from None

    from distributed.security import Security

    tls = Security().get_connection_args("client")  # tls://: the certificates in Dask's config, as Client's

    async def shake():
        comm = await asyncio.wait_for(handshake(address, timeout=CONNECT_S, **tls), CONNECT_S)
        await comm.close()

    with ThreadPoolExecutor(1) as pool:  # its own event loop, whatever loop the caller runs
        try:
            pool.submit(asyncio.run, shake()).result()
        except Exception as e:  # noqa: BLE001 -- whatever the reply, it is not a scheduler's
            why = (f"no Dask handshake within {CONNECT_S:g} s" if isinstance(e, TimeoutError) else
                   "its reply is not Dask's" + ("" if isinstance(e, MemoryError) else f": {_first_line(e)}"))
            raise EngineError(f"{address}: something listens there, but not a Dask scheduler ({why}); a "
                              "scheduler listens on 8786 unless told otherwise, its dashboard (HTTP) on 8787") from None


class Batches:
    """The points still to run, handed out a few at a time: one point per task until some have come back,
    then as many as take about TASK_S (a Dask task costs the scheduler a few ms of CPU: a sweep of
    short runs would spend a tenth of a core on it)."""

    def __init__(self, points):
        self.todo, self.done, self.seconds = collections.deque(points), 0, 0.0

    def finished(self, rows) -> None:
        self.done += len(rows)
        self.seconds += sum(r["wall_s"] for r in rows)

    def take(self) -> list:
        size = 1 if self.done < 2 or self.seconds <= 0 else math.ceil(TASK_S / (self.seconds / self.done))
        return [self.todo.popleft() for _ in range(min(len(self.todo), max(1, min(MAX_BATCH, size))))]


def dask(points, on_row, scheduler: str = "local", workers: int | None = None, client=None) -> list:
    """Run points on a Dask cluster (see connect), or on `client`'s if one is given (it stays open): tasks
    of a few points (Batches), two tasks per worker thread in flight."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    own = client is None
    cluster = None
    if own:
        client, cluster = connect(scheduler, workers)
    batches, running, lost = Batches(points), {}, []
    # the client's own loop: as_completed would take the default client's, and a result lost with its worker
    # (and so computed again) would then be awaited on the wrong loop
    flow = as_completed(loop=client.loop, with_results=True, raise_errors=False)
    try:
        threads, asked = 1, 0.0
        while batches.todo or running:
            if time.monotonic() - asked > 1.0:  # workers come and go
                threads, asked = max(1, sum(client.nthreads().values())), time.monotonic()
            while batches.todo and len(running) < 2 * threads:
                batch = batches.take()
                key = "flipwalker-sweep-" + hashlib.sha256(" ".join(p.key for p in batch).encode()).hexdigest()[:24]
                future = client.submit(run_points, batch, key=key, pure=False)
                running[future] = batch
                flow.add(future)
            future, result = next(flow)
            batch = running.pop(future)
            if future.status == "finished":
                batches.finished(result)
                for row in result:
                    on_row(row)
            elif future.status != "error":  # cancelled by someone else on a shared cluster
                raise EngineError(f"the Dask cluster dropped {len(batch)} points ({future.status})")
            elif isinstance(result[1], KilledWorker):
                lost += batch
            else:
                raise result[1].with_traceback(result[2])
            future.release()
    except BaseException:
        if running:
            client.cancel(list(running))
        raise
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    return lost
