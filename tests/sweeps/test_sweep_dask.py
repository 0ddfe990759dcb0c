"""The Dask engine on a LocalCluster of 2 worker processes over TCP on loopback: the local engine's rows,
resume, a killed worker, and an unreachable scheduler as one clear error."""

import os
import socket

import pyarrow.parquet as pq
import pytest
from sweep_kit import Interrupt, KillOne, comparable, tiny

from flipwalker import sweeps


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", protocol="tcp",
                      dashboard_address=None) as c, Client(c) as client:
        assert c.scheduler_address.startswith("tcp://127.0.0.1:")
        yield c.scheduler_address, client


def test_a_local_cluster_gives_the_local_engines_rows(cluster, reference, tmp_path):
    address, _ = cluster
    result = sweeps.run(tiny(n_legs=3), tmp_path / "r.parquet", scheduler=address)
    assert result.lost == [] and result.ran == 12
    assert comparable(result.rows) == comparable(reference.rows)


def test_ctrl_c_keeps_finished_rows_and_a_rerun_runs_only_the_rest(cluster, reference, tmp_path):
    address, _ = cluster
    out = tmp_path / "r.parquet"
    with pytest.raises(KeyboardInterrupt):
        sweeps.run(tiny(n_legs=3), out, scheduler=address, progress=Interrupt(after=3 + 3))
    kept = len(sweeps.Store(out, "walk").keys())
    assert kept == 6
    again = sweeps.run(tiny(n_legs=3), out, scheduler=address)
    assert again.kept == 6 and again.ran == 6
    assert comparable(again.rows) == comparable(reference.rows)


def test_a_worker_killed_mid_sweep_loses_no_point(cluster, reference, tmp_path):
    address, client = cluster
    kill = KillOne(lambda: sorted(client.run(os.getpid).values()))
    result = sweeps.run(tiny(n_legs=3), tmp_path / "r.parquet", scheduler=address, progress=kill)
    assert kill.killed is not None and result.lost == []
    keys = pq.read_table(tmp_path / "r.parquet").column("key").to_pylist()
    assert len(keys) == len(set(keys)) == 12
    assert kill.killed not in client.run(os.getpid).values()  # the nanny started a new worker in its place
    assert comparable(result.rows) == comparable(reference.rows)


def test_an_unreachable_scheduler_is_one_clear_error(monkeypatch, tmp_path):
    monkeypatch.setattr(sweeps.engines, "CONNECT_S", 1.0)
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(sweeps.EngineError, match=f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}"):
        sweeps.run(tiny(), tmp_path / "r.parquet", scheduler=f"tcp://127.0.0.1:{port}")


def test_the_local_cluster_is_nobody_elses_and_opens_no_dashboard():
    import gc

    import httpx
    from distributed import Client
    from distributed.security import Security

    client, cluster = sweeps.engines.connect("local", 1)
    try:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:") and client.submit(sum, [1, 2]).result() == 3
        for stranger in ({}, {"security": Security.temporary()}):  # no certificate, or one of its own
            with pytest.raises((OSError, TimeoutError, TypeError)):
                Client(address, timeout=3, **stranger)
            gc.collect()  # a refused Client's __del__ here: run by the GC inside a loop runner's lock it
            # deadlocked once (CI, 600 s until pytest-timeout)
        with pytest.raises((OSError, AssertionError)):  # now and then distributed's comm asserts on the TLS reply
            Client(address.replace("tls://", "tcp://"), timeout=3)
        gc.collect()
        ports = [s.getsockname()[1] for s in cluster.scheduler.http_server._sockets.values()]
        assert ports and 8787 not in ports  # a scheduler always listens for HTTP: a free port, serving nothing
        for path in ("/status", "/info/main/workers.html", "/json/counts.json", "/health"):
            assert httpx.get(f"http://127.0.0.1:{ports[0]}{path}", timeout=5).status_code == 404, path
    finally:
        client.close()
        cluster.close()
