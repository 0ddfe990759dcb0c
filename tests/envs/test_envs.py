"""FlipWalker-v0: Gymnasium's checker and conventions (TimeLimit, truncation, seeded terrain, reset options,
clipping, make_vec), seeded determinism, bad actions, reward, endings, cameras and real-time pacing."""

import ast
import inspect
import re
import time
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker

from flipwalker import envs
from flipwalker.design.flipping import G
from flipwalker.design.params import MODEL_L
from flipwalker.envs import ENERGY_WEIGHT, MAX_EPISODE_STEPS, FlipWalkerEnv
from flipwalker.gait import GAIT_DT
from flipwalker.sim.views import RealTime, has_display

DRIVE = np.array([0.0, 0.0, 1.0, 1.0], dtype=np.float32)


@pytest.fixture(scope="module")
def env():
    e = FlipWalkerEnv(render_mode="rgb_array")
    yield e
    e.close()


def test_registered_id_passes_gymnasium_checker_without_warnings():
    made = gym.make("FlipWalker-v0", render_mode="rgb_array")
    assert isinstance(made.unwrapped, FlipWalkerEnv)
    assert made.spec.max_episode_steps == MAX_EPISODE_STEPS and made.unwrapped.dt == pytest.approx(GAIT_DT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # the checker opens every declared render mode, "human" too, which needs a desktop display
        check_env(made.unwrapped, skip_render_check=not has_display())
        env_render_passive_checker(made.unwrapped)
    made.close()


def test_the_docstring_tables_every_argument_and_tells_how_to_check_without_a_display(monkeypatch):
    doc = inspect.getdoc(FlipWalkerEnv)
    rows = dict(re.findall(r"^\| `(\w+)` +\| [^|]+\| `([^`]+)` +\|", doc, re.M))
    defaults = {name: p.default for name, p in inspect.signature(FlipWalkerEnv).parameters.items()}
    assert rows.keys() == defaults.keys()
    assert {name: ast.literal_eval(rows[name]) for name in defaults if name != "design"} == {
        name: value for name, value in defaults.items() if name != "design"}
    assert defaults["design"] is MODEL_L and rows["design"] == "MODEL_L"
    assert "## Version History" in doc and "* v0:" in doc
    assert "check_env(env.unwrapped, skip_render_check=True)" in doc
    monkeypatch.setattr(envs, "has_display", lambda: False)  # what the docstring says, as it happens
    with pytest.raises(RuntimeError, match="desktop display"):
        check_env(gym.make("FlipWalker-v0").unwrapped)


def test_the_registered_time_limit_truncates():
    short = gym.make("FlipWalker-v0", max_episode_steps=3)
    short.reset(seed=0)
    ends = [short.step(DRIVE)[2:4] for _ in range(3)]
    assert ends == [(False, False), (False, False), (False, True)]
    short.reset(seed=0)
    assert short.step(DRIVE)[3] is False


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_runs_two_envs_and_resets_them_after_the_time_limit(mode):
    envs = gym.make_vec("FlipWalker-v0", num_envs=2, max_episode_steps=3, vectorization_mode=mode)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 17) and not np.array_equal(obs[0], obs[1])  # seeds 0 and 1: other noise
    truncated = [envs.step(np.tile(DRIVE, (2, 1)))[3] for _ in range(4)]
    assert [t.tolist() for t in truncated[:3]] == [[False, False], [False, False], [True, True]]
    assert truncated[3].tolist() == [False, False]  # the step after the end resets them (autoreset)
    envs.close()


def rollout(env, seed, n=40):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(1)
    out = [obs]
    for _ in range(n):
        out.append(env.step(rng.uniform(-1, 1, 4).astype(np.float32))[0])
    return np.array(out)


def test_same_seed_same_observations_other_seed_other_noise(env):
    first, again = rollout(env, 7), rollout(env, 7)
    assert np.array_equal(first, again)
    assert not np.array_equal(first[0], rollout(env, 8, n=0)[0])  # the IMU bias and noise follow the seed


@pytest.mark.parametrize("action, match", [
    (np.array([np.nan, 0.0, 0.0, 0.0]), "finite"),
    (np.array([0.0, 0.0, 1.0]), r"shape \(3,\)"),
    ("forward", "4 numbers"),
])
def test_bad_action_raises_and_moves_nothing(env, action, match):
    env.reset(seed=0)
    env.step(DRIVE)
    before = (env.twin.data.qpos.copy(), env.twin.data.ctrl.copy(), env.twin.now(), env.twin.power.energy)
    with pytest.raises(ValueError, match=match):
        env.step(action)
    after = (env.twin.data.qpos, env.twin.data.ctrl, env.twin.now(), env.twin.power.energy)
    assert all(np.array_equal(b, a) for b, a in zip(before, after))
    env.step(DRIVE)  # the episode goes on


def test_actions_outside_the_box_are_clipped_to_it(env):
    def steps(action):
        env.reset(seed=3)
        return [env.step(action)[0] for _ in range(5)]

    assert np.array_equal(steps(np.array([0.0, 1.5, -7.0, 2.0])), steps(np.array([0.0, 1.0, -1.0, 1.0])))
    assert env.twin.data.ctrl.tolist() == [0.0, env.twin.leg_limit, -1.0, 1.0]


def test_reward_is_progress_less_energy_and_driving_forward_pays(env):
    _, info = env.reset(seed=0)
    x0, e0 = info["centroid"][0], info["energy_j"]
    total = 0.0
    for _ in range(50):
        _, reward, terminated, truncated, info = env.step(DRIVE)
        total += reward
    progress = info["centroid"][0] - x0
    assert progress > 0.15  # about 0.24 m/s on the wheels for 1 s
    cost = ENERGY_WEIGHT * (info["energy_j"] - e0) / (env.design.mass * G)
    assert 0 < cost < progress and total == pytest.approx(progress - cost, rel=1e-6)
    env.reset(seed=0)
    back = sum(env.step(-DRIVE)[1] for _ in range(50))
    assert back < 0


def test_legs_follow_the_normalised_targets(env):
    env.reset(seed=0)
    for _ in range(40):
        obs = env.step(np.array([0.5, -0.5, 0.0, 0.0], dtype=np.float32))[0]
    assert obs[12] == pytest.approx(0.5 * env.twin.leg_limit, abs=0.05)
    assert obs[13] == pytest.approx(-0.5 * env.twin.leg_limit, abs=0.05)


def test_leaving_the_arena_truncates():
    small = FlipWalkerEnv(arena=0.1)
    _, info = small.reset(seed=0)
    for step in range(100):
        _, _, terminated, truncated, _ = small.step(DRIVE)
        if terminated or truncated:
            break
    assert truncated and not terminated and 0.1 < small.twin.centroid()[0] - info["centroid"][0] < 0.2
    with pytest.raises(RuntimeError, match="reset"):
        small.step(DRIVE)


def stones(env):
    return env.twin.model.geom_pos[[env.twin.model.geom(f"stone{i}").id for i in range(3)]].copy()


def test_a_seed_lays_out_a_seeded_terrain_afresh_and_the_same_seed_the_same_one():
    rocks = FlipWalkerEnv(terrain="rocks")
    rocks.reset(seed=0)
    first, twin = stones(rocks), rocks.twin
    rocks.reset()  # no seed: the same ground, new noise
    assert rocks.twin is twin
    rocks.reset(seed=1)
    assert not np.array_equal(stones(rocks), first)
    rocks.reset(seed=0)
    assert np.array_equal(stones(rocks), first)
    floor = FlipWalkerEnv()
    floor.reset(seed=0)
    twin = floor.twin
    floor.reset(seed=1)
    assert floor.twin is twin  # nothing on a plain floor depends on the seed: no rebuild


def test_reset_options_change_the_terrain_and_the_model():
    env = FlipWalkerEnv()
    obs, _ = env.reset(seed=0, options={"terrain": "marble", "model": "s"})
    assert env.twin.terrain == "marble" and env.design.name == "S" and env.twin.design.name == "S"
    assert env.observation_space.contains(obs)
    env.reset()  # the options hold for the next episodes
    assert env.twin.terrain == "marble" and env.design.name == "S"
    for options, match in (({"ground": "rocks"}, "allowed 'terrain' and 'model'"), ({"model": "X"}, "'S', 'L'"),
                           ({"terrain": "lava"}, "unknown terrain")):
        with pytest.raises(ValueError, match=match):
            env.reset(options=options)


def test_divergence_terminates_with_the_reason(env):
    env.reset(seed=0)
    env.twin.data.qvel[:] = 1e4  # a state no physics can continue from
    obs, reward, terminated, truncated, info = env.step(DRIVE)
    assert terminated and not truncated and reward == 0.0 and "diverged" in info["error"]
    assert np.all(np.isfinite(obs))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(DRIVE)


def test_render_is_the_onboard_camera_or_a_chase_camera(env):
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 1.0
    assert FlipWalkerEnv().render() is None
    chase = FlipWalkerEnv(render_mode="rgb_array", camera="chase", width=160, height=120)
    chase.reset(seed=0)
    view = chase.render()
    assert view.shape == (120, 160, 3) and view.std() > 1.0
    onboard = FlipWalkerEnv(render_mode="rgb_array", width=160, height=120)
    onboard.reset(seed=0)
    assert np.abs(view.astype(int) - onboard.render()).mean() > 10  # another view of the same moment
    chase.close()
    onboard.close()
    for kwargs, match in (({"render_mode": "ansi"}, "render_mode"), ({"camera": "top"}, "camera"),
                          ({"width": 4000}, "640 x 480")):
        with pytest.raises(ValueError, match=match):
            FlipWalkerEnv(**kwargs)


def test_human_mode_without_a_display_says_so(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="display"):
        gym.make("FlipWalker-v0", render_mode="human")


def test_real_time_pacing_waits_for_the_wall_clock():
    sim = [0.0]
    clock = RealTime(lambda: sim[0])
    start = time.perf_counter()
    for _ in range(10):
        sim[0] += 0.02
        clock.wait()
    assert 0.2 <= time.perf_counter() - start < 0.5
    sim[0] += 5.0  # far ahead of a clock that is then restarted: no long sleep is owed
    clock.restart()
    start = time.perf_counter()
    clock.wait()
    assert time.perf_counter() - start < 0.05
