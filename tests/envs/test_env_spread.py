"""FlipWalker-v0 with spread=True: every reset draws a physical robot (sim.trials), reproducibly from the seed."""

import gymnasium as gym
import numpy as np

import flipwalker.envs  # noqa: F401  (registers FlipWalker-v0)
from flipwalker.sim.trials import check


def _walk(env, steps=60):
    action = np.array([0.8, -0.8, 0.6, 0.6], dtype=np.float32)
    return [env.step(action)[0] for _ in range(steps)]


def test_each_reset_draws_a_robot_the_seed_repeats_and_the_mean_robot_is_not_one_of_them():
    one, two = gym.make("FlipWalker-v0", spread=True), gym.make("FlipWalker-v0", spread=True)
    obs, info = one.reset(seed=7)
    check(info["trial"])  # inside every documented range
    again, info_again = two.reset(seed=7)
    assert info_again["trial"] == info["trial"] and (again == obs).all()
    assert all((a == b).all() for a, b in zip(_walk(one), _walk(two)))  # the same robot walks the same
    _, other = one.reset()
    assert other["trial"] != info["trial"]  # a new episode, a new robot
    mean = gym.make("FlipWalker-v0")
    _, plain = mean.reset(seed=7)
    assert "trial" not in plain
    two.reset(seed=7)
    assert not all((a == b).all() for a, b in zip(_walk(mean), _walk(two)))  # a drawn robot is another robot


def test_v1_builds_the_shipped_calibration_and_v0_keeps_the_datasheet_twin():
    from flipwalker.sim.profile import DEFAULT, load

    v1, v0 = gym.make("FlipWalker-v1"), gym.make("FlipWalker-v0")
    assert v1.unwrapped.profile == load(DEFAULT) and v0.unwrapped.profile is None
    v1.reset(seed=3)
    v0.reset(seed=3)
    assert not all((a == b).all() for a, b in zip(_walk(v1), _walk(v0)))  # the fitted robot walks otherwise
    v1.close()
    v0.close()
