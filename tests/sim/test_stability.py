"""50 seeded random leg and wheel command sequences: no NaN, no warning, the joint holds within 1 mm.

Also the Twin's cheap bookkeeping against the exact one: the energy it samples once per window (at a
random step) matches the per-step integral of the same walk.
"""

import numpy as np
import pytest

import flipwalker.sim.body as body_module
from flipwalker.sim import SimulationError
from flipwalker import experiments
from flipwalker.design.params import MODEL_L
from flipwalker.sim import Twin


@pytest.fixture(scope="module")
def twin():
    return Twin()


@pytest.mark.parametrize("seed", range(50))
def test_random_commands_stay_stable(twin, seed):
    twin.reset(seed=seed)
    rng = np.random.default_rng(seed)
    limit = twin.leg_limit
    steps = int(round(0.1 / twin.timestep))
    worst = 0.0
    for _ in range(8):  # 0.8 s, a new command every 0.1 s
        twin.set_leg("a", float(rng.uniform(-limit, limit)))
        twin.set_leg("b", float(rng.uniform(-limit, limit)))
        twin.set_wheels(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)))
        for _ in range(steps):  # raises SimulationError on NaN, MuJoCo warnings or runaway speeds
            twin.step(1)
            worst = max(worst, twin.joint.error(twin.data))  # every step, not only the Twin's samples
    assert sum(w.number for w in twin.data.warning) == 0
    assert np.isfinite(twin.data.qpos).all()
    assert worst < 1e-3
    assert twin.max_joint_error <= worst


def _walk_energy():
    run = experiments.Run(MODEL_L, seed=0)
    for _ in range(8):
        assert run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) == "done"
    return run.twin.power.energy, run.twin.segment_pose("b")


def test_sampled_energy_matches_the_per_step_integral(monkeypatch):
    sampled, pose = _walk_energy()
    monkeypatch.setattr(body_module, "POWER_DT", 1e-9)  # a window of one step: every step sampled
    exact, same_pose = _walk_energy()
    assert same_pose == pose  # sampling does not touch the physics
    # one sample per 20 ms window at a random step is unbiased but noisy: the servo's stall-current bursts
    # fill few windows, so over two cycles it came within -1.7 % to +1.0 % of the exact integral (seeds
    # 0-3; mean -0.3 %); a window counted at the wrong length would be off by far more
    assert sampled == pytest.approx(exact, rel=0.025)


def test_a_nan_state_stops_the_run_with_the_warning_after_a_reset_too(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to MUJOCO_LOG.TXT in the working directory
    t = Twin()
    for _ in range(2):  # the Twin keeps views of data's warning counters: they must survive reset()
        t.reset()
        t.step(3)
        t.data.qpos[0] = float("nan")
        with pytest.raises(SimulationError, match="mjWARN_BADQPOS"):
            t.step(3)
