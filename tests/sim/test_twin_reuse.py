"""A kept Twin, rewound, runs as a new one would: sweeps keep one per design and worker (harness.keep_twins)."""

from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.experiments import harness, run_drive, run_flip


def _walks(runs):
    """Each run's result without its wall time, and the Twin it ran on."""
    out = []
    for design, terrain, seed in runs:
        seen = []
        r = run_flip(design, cycles=2, seed=seed, terrain=terrain, frame_hook=lambda twin: seen.append(twin))
        out.append(({k: v for k, v in r.as_dict().items() if k != "wall_seconds"}, seen[0]))
    return out


RUNS = [(MODEL_S, "floor", 3), (MODEL_S, "floor", 4), (MODEL_S, "floor", 3),  # one design: kept
        (MODEL_L, "floor", 3),  # another design: a new twin
        (MODEL_L, "rocks", 1), (MODEL_L, "rocks", 2)]  # stones laid by the seed: a new world each


def test_a_kept_twin_walks_bit_for_bit_as_a_new_one_and_only_in_the_same_world():
    fresh = _walks(RUNS)
    with harness.reusing_twins():
        kept = _walks(RUNS)
    assert [r for r, _ in kept] == [r for r, _ in fresh]
    twins = [t for _, t in kept]
    assert twins[0] is twins[1] is twins[2]
    assert len({id(t) for t in twins[2:]}) == 4
    assert len({id(t) for _, t in fresh}) == len(RUNS)  # off by default: a new Twin each run


def test_a_drive_after_a_walk_on_the_kept_twin_is_as_on_a_new_one():
    fresh = run_drive(MODEL_S, distance=0.3, seed=5).as_dict()
    with harness.reusing_twins():
        run_flip(MODEL_S, cycles=1, seed=2)
        kept = run_drive(MODEL_S, distance=0.3, seed=5).as_dict()
    fresh.pop("wall_seconds"), kept.pop("wall_seconds")
    assert kept == fresh


def test_asking_again_while_on_keeps_the_twin_as_a_dask_worker_thread_does_at_each_task():
    with harness.reusing_twins():
        first = _walks([(MODEL_S, "floor", 1)])[0][1]
        harness.keep_twins()
        assert _walks([(MODEL_S, "floor", 2)])[0][1] is first
    assert _walks([(MODEL_S, "floor", 2)])[0][1] is not first  # off again after the block
