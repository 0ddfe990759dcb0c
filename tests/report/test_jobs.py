"""report.jobs: the same results in a pool of processes as in this one, their progress relayed, the parent's
Conditions in every worker, and a job's error ends the pool and comes up."""

import os

import pytest

from flipwalker.experiments.harness import Conditions, under
from flipwalker.report.jobs import run_jobs


def square(x, progress):
    if progress is not None:
        progress("square %d" % x, 1, 1)
    return x * x, os.getpid()


def profile_seen(progress):
    from flipwalker.experiments.harness import conditions

    return conditions().profile, conditions().spread


def broken(progress):
    raise ValueError("a twin diverged")


def test_a_pool_gives_what_one_process_gives_and_relays_progress():
    jobs = {f"j{x}": (square, x) for x in range(4)}
    calls = []
    alone, _ = run_jobs(jobs, workers=1)
    pooled, took = run_jobs(jobs, progress=lambda *a: calls.append(a), workers=2)
    assert {k: v[0] for k, v in pooled.items()} == {k: v[0] for k, v in alone.items()} == {"j0": 0, "j1": 1, "j2": 4,
                                                                                             "j3": 9}
    assert {v[1] for v in alone.values()} == {os.getpid()} and os.getpid() not in {v[1] for v in pooled.values()}
    assert sorted(calls) == [("square %d" % x, 1, 1) for x in range(4)] and set(took) == set(jobs)


def test_the_workers_run_under_the_parents_conditions():
    with under(Conditions(spread=True, profile={"factors": {"wheel_torque": 0.7}})):
        done, _ = run_jobs({"a": (profile_seen,), "b": (profile_seen,)}, workers=2)
    assert done["a"] == done["b"] == ({"factors": {"wheel_torque": 0.7}}, True)


def test_a_jobs_error_comes_up_from_the_pool():
    with pytest.raises(ValueError, match="a twin diverged"):
        run_jobs({"fine": (square, 2), "bad": (broken,)}, workers=2)
