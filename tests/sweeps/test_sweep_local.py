"""The local engine: worker processes give this process's rows; Ctrl-C keeps rows and a rerun runs only
what is missing; a worker killed mid-sweep loses no point."""

import pyarrow.parquet as pq
import pytest
from sweep_kit import Interrupt, KillOne, comparable, pool_workers, tiny

from flipwalker import sweeps
from flipwalker.sweeps import catalog


def test_every_point_is_a_row_with_its_inputs_outputs_and_bookkeeping(reference):
    rows = reference.rows
    assert len(rows) == 12 and reference.ran == 12 and reference.kept == 0 and reference.lost == []
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == 9 and all(r["outcome"] == "done" and r["speed_bl_per_s"] > 0.3 and r["wall_s"] > 0 for r in ok)
    bad = [r for r in rows if r["status"] == "invalid"]
    assert len(bad) == 3 and all("longer than the servo offset" in r["reason"] and r["speed_bl_per_s"] is None
                                 for r in bad)
    assert {r["leg_length"] for r in rows} == {0.11, 0.115, 0.12, 0.02} and {r["seed"] for r in rows} == {0, 1, 2}
    assert all(r["version"] == catalog.version() and r["mass"] == pytest.approx(0.49238, rel=0.5) for r in rows)
    assert all(r["cycles"] == 1 and r["terrain"] == "floor" and r["target_distance_m"] is None for r in rows)


def test_two_worker_processes_give_the_same_rows(reference, tmp_path):
    two = sweeps.run(tiny(n_legs=3), tmp_path / "r.parquet", workers=2)
    assert comparable(two.rows) == comparable(reference.rows)
    table = pq.read_table(tmp_path / "r.parquet")  # the folder reads as one table
    assert table.num_rows == 12 and table.schema == sweeps.store.schema("walk")


def test_pandas_reads_the_folder_as_readme_says(tmp_path):
    """README: `pandas.read_parquet("r.parquet")`; the [scale] extra installs pandas for it."""
    import pandas

    result = sweeps.run(tiny(n_legs=1, seeds=1), tmp_path / "r.parquet", workers=1)
    frame = pandas.read_parquet(tmp_path / "r.parquet")
    assert len(frame) == len(result.rows) == 2 and set(frame["status"]) == {"ok", "invalid"}
    assert sorted(frame["leg_length"]) == pytest.approx([0.02, 0.11])


def test_ctrl_c_keeps_finished_rows_and_a_rerun_runs_only_the_rest(reference, tmp_path):
    out = tmp_path / "r.parquet"
    with pytest.raises(KeyboardInterrupt):
        sweeps.run(tiny(n_legs=3), out, workers=2, progress=Interrupt(after=4 + 3))  # 3 invalid rows first
    kept = len(sweeps.Store(out, "walk").keys())
    assert 4 + 3 <= kept < 12
    again = sweeps.run(tiny(n_legs=3), out, workers=2)
    assert again.kept == kept and again.ran == 12 - kept
    assert comparable(again.rows) == comparable(reference.rows)
    assert sweeps.run(tiny(n_legs=3), out, workers=2).ran == 0


def test_a_damaged_row_is_set_aside_and_run_again_on_resume(reference, tmp_path):
    out = tmp_path / "r.parquet"
    first = sweeps.run(tiny(n_legs=3), out, workers=1)
    store = sweeps.Store(out, "walk")
    victim, other = sorted(store.keys())[:2]
    whole = store.path(victim).read_bytes()
    store.path(victim).write_bytes(whole[: len(whole) // 2])  # truncated (a full disk, an interrupted copy)
    store.path(other).write_bytes(b"")
    again = sweeps.run(tiny(n_legs=3), out, workers=1)
    assert again.damaged == 2 and again.ran == 2 and again.kept == 10
    assert comparable(again.rows) == comparable(first.rows)
    assert sorted(p.name for p in (out / sweeps.store.DAMAGED).iterdir()) == sorted(
        store.path(k).name for k in (victim, other))
    assert pq.read_table(out).num_rows == 12  # the folder reads back whole, the set-aside files skipped


def test_a_worker_killed_mid_sweep_loses_no_point(reference, tmp_path):
    kill = KillOne(lambda: [p.pid for p in pool_workers()])
    result = sweeps.run(tiny(n_legs=3), tmp_path / "r.parquet", workers=2, progress=kill)
    assert kill.killed is not None and result.lost == []
    keys = pq.read_table(tmp_path / "r.parquet").column("key").to_pylist()
    assert len(keys) == len(set(keys)) == 12  # every point once
    assert comparable(result.rows) == comparable(reference.rows)
