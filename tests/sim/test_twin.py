"""The Twin as a Body: range checks that move nothing, sensors at rest, seeds, camera, divergence."""

import ctypes.util
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from flipwalker.sim import SimulationError, Twin
from needs import unavailable


@pytest.fixture(scope="module")
def twin():
    return Twin(seed=3)


def test_leg_beyond_the_servo_range_raises_and_moves_nothing(twin):
    twin.reset()
    twin.set_leg("a", math.radians(30))
    before = twin.data.ctrl.copy()
    for bad in (math.radians(135.5), -math.radians(140), float("nan"), "10", True):
        with pytest.raises(ValueError):
            twin.set_leg("a", bad)
    with pytest.raises(ValueError):
        twin.set_leg("c", 0.0)
    for bad in (1.01, -2.0, float("nan")):
        with pytest.raises(ValueError):
            twin.set_wheels(bad, 0.0)
    assert (twin.data.ctrl == before).all()
    twin.set_leg("a", math.radians(135))  # the limit itself is allowed


def test_sensors_at_rest(twin):
    twin.reset()
    twin.advance(0.2)
    for s in "ab":
        acc, gyro = twin.imu(s)
        assert acc[2] == pytest.approx(9.81, abs=0.4)
        assert max(abs(g) for g in gyro) < 0.05
    volts, amps = twin.battery()
    assert 3.9 < volts < 4.2
    idle = twin.design.idle_power
    assert idle < volts * amps < idle + 0.5  # idle draw plus the servos holding the legs
    assert twin.leg_angle("b") == pytest.approx(0.0, abs=0.05)


def test_same_seed_same_readings_other_seed_other_bias():
    a, b, c = Twin(seed=7), Twin(seed=7), Twin(seed=8)
    for t in (a, b, c):
        t.set_leg("b", 1.0)
        t.advance(0.3)
    assert a.imu("b") == b.imu("b")
    assert a.segment_pose("b") == b.segment_pose("b")
    assert a.imu("b") != c.imu("b")


def test_servo_speed_is_limited_by_the_no_load_speed(twin):
    twin.reset()
    twin.set_leg("a", -math.radians(90))  # swings up into free air
    twin.advance(0.1)
    speed = abs(twin.data.qvel[twin.model.jnt_dofadr[twin.model.joint("a_servo").id]])
    assert speed <= twin.design.servo_no_load_speed * 1.01


def test_onboard_camera_renders_offscreen(twin):
    twin.reset()
    frame = twin.camera_frame(320, 240)
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # sky and floor, not a blank buffer


def test_divergence_raises_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to MUJOCO_LOG.TXT in the working directory
    t = Twin()
    t.data.qvel[:] = 1e9
    with pytest.raises(SimulationError, match="diverged"):
        t.step(5)


def test_reset_drops_the_commands(twin):
    twin.set_leg("a", 1.0)
    twin.set_wheels(0.5, -0.5)
    twin.reset()
    assert (twin.data.ctrl == 0.0).all()  # legs' targets folded, wheels off


RENDER_IN_A_FRESH_PROCESS = """
import numpy as np, gymnasium as gym, flipwalker.envs
env = gym.make("FlipWalker-v0", render_mode="rgb_array")
env.reset(seed=0)
frame = env.render()
env.close()
print(frame.shape, int(frame.std() > 5))
"""


@pytest.mark.parametrize("backend, library", [("egl", "libEGL.so.1"), ("osmesa", "libOSMesa.so.8")])
def test_the_camera_renders_without_a_gpu_on_both_mesa_backends_and_exits_quietly(backend, library):
    # the two ways to render on a machine without a GPU; a renderer left open at exit made
    # OSMesa print a traceback, which is why env.close() frees it
    if ctypes.util.find_library(library.split(".")[0][3:]) is None:
        unavailable("%s (Debian's Mesa) is not installed" % library)
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    done = subprocess.run([sys.executable, "-c", RENDER_IN_A_FRESH_PROCESS], env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["(240,", "320,", "3)", "1"]
    assert "Traceback" not in done.stderr, done.stderr[-2000:]


def test_reset_keeps_the_body_clock_running(twin):
    # Body.now is monotonic: the gait and the controller keep time stamps of it across a reset
    twin.advance(0.3)
    before = twin.now()
    twin.reset()
    assert twin.now() >= before
    twin.advance(0.1)
    assert twin.now() == pytest.approx(before + 0.1, abs=1e-9)
