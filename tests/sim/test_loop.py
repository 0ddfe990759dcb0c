"""sim.loop.GaitLoop: one loop for the experiments, the served twin and the env."""

import pytest

from flipwalker import experiments
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.server.runner import TwinRunner
from flipwalker.sim import Twin
from flipwalker.sim.loop import GaitLoop

STEP = {"cmd": "step", "direction": "forward"}


def test_a_period_the_physics_step_does_not_divide_is_refused():
    twin = Twin(MODEL_S)
    h = twin.timestep
    with pytest.raises(ValueError, match="not a whole number of the physics' %g s steps" % h):
        GaitLoop(twin, period=2.5 * h)
    with pytest.raises(ValueError, match="not a whole number"):
        GaitLoop(twin, period=0.2 * h)
    loop = GaitLoop(twin, period=6 * h)
    t0 = twin.now()
    assert loop.tick() == [] and loop.steps == 6 and twin.now() - t0 == pytest.approx(6 * h)


def test_hooks_see_each_tick_after_its_step_with_the_outcomes():
    twin = Twin(MODEL_S)
    run = experiments.Run(MODEL_S)
    seen = []
    loop = GaitLoop(twin, [run.sequencer], hooks=[lambda outcomes: seen.append((twin.now(), outcomes))])
    t0 = twin.now()
    loop.tick()
    loop.tick()
    assert [t - t0 for t, _ in seen] == pytest.approx([0.02, 0.04]) and seen[0][1] == [None]


@pytest.mark.parametrize("seed", [0, 7])
def test_the_served_twin_walks_the_trajectory_an_experiment_walks_bit_for_bit(seed):
    run = experiments.Run(MODEL_L, seed=seed)
    done = [run.command(STEP, timeout=20.0) for _ in range(2)]
    # its loop ticked by hand (the thread would pace it), faster than the wall-clock deadman could notice
    runner = TwinRunner.build(MODEL_L, seed=seed, controller_options={"deadman_s": 60.0})
    served, lease = [], {}
    for _ in range(2):
        status, record = runner.answer({**STEP, **lease}, holder="one client")
        assert status == 202, record
        lease = {"lease": record.get("lease", lease.get("lease"))}
        while runner.outcome(record["id"])["status"] == "running":
            runner.loop.tick()
        served.append(runner.outcome(record["id"])["status"])
    assert done == served == ["done", "done"]
    ours, theirs = run.twin, runner.twin
    assert ours.now() == theirs.now()
    assert ours.data.qpos.tolist() == theirs.data.qpos.tolist()
    assert ours.power.energy == theirs.power.energy and ours.max_joint_error == theirs.max_joint_error
