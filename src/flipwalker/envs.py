"""Floor 4: a Gymnasium environment over the Twin, "FlipWalker-v0" (registered when this module is imported).

Action, four numbers in [-1, 1]: the leg targets of segments a and b (times the servo's limit, +-135 deg
for the DS3225) and the left and right wheel duties. Held for one gait tick (1 / protocol.GAIT_HZ, 20 ms).
An action out of the box, of the wrong shape or not finite raises ValueError and moves nothing.

Observation, 17 float32, only what the robot itself senses (the Body interface), so a policy learnt here
needs nothing the ESP32 lacks:
    0-2   segment a accelerometer, m/s^2      3-5   segment a gyro, rad/s
    6-8   segment b accelerometer, m/s^2      9-11  segment b gyro, rad/s
    12-13 leg angles a, b, rad                14-15 wheel speeds left, right, rad/s
    16    joint bend, rad in [-pi, pi]: b's pitch less a's, each from its accelerometer (gravity
          direction, gait.estimator.tilt) as the robot would estimate it; 0 flat, +-pi stacked.
IMU readings carry the twin's seeded bias and noise and saturate at the MPU-6050's widest full scale
(+-16 g, +-2000 deg/s) as the chip does; wheel speeds are bounded by the twin's divergence limit.

Reward per step: forward progress of the robot's centroid (mean of the two segments' centres) along +x, m,
less ENERGY_WEIGHT times the energy drawn from the cell in that step (the twin's power model, idle draw
included) expressed as metres of lift, E / (m g). A gait is rewarded while its cost of transport stays
below 1 / ENERGY_WEIGHT (the paper's flipping CoT is 16.98, driving 3.27).

Terminated when the physics diverges (SimulationError, reason in info["error"]) or the centroid leaves
the floor region (|x| or |y| beyond `arena` m of the start, or `fall` m below the ground). Truncated after
`max_episode_steps`. reset(seed=...) is reproducible: the same seed gives the same observations bit for
bit. render_mode "rgb_array" returns the onboard camera (segment a's), uint8 (240, 320, 3).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from flipwalker.design.flipping import G
from flipwalker.design.params import MODEL_L, Design
from flipwalker.gait.estimator import tilt
from flipwalker.protocol import GAIT_HZ
from flipwalker.sim import SimulationError, Twin
from flipwalker.sim.twin import MAX_SPEED

ENERGY_WEIGHT = 0.01
"""Reward per metre of lift-equivalent energy: 1 / ENERGY_WEIGHT is the break-even cost of transport."""

ACC_RANGE, GYRO_RANGE = 16.0 * G, math.radians(2000.0)  # MPU-6050 full scale, m/s^2 and rad/s
HIGH = np.array([ACC_RANGE] * 3 + [GYRO_RANGE] * 3 + [ACC_RANGE] * 3 + [GYRO_RANGE] * 3
                + [math.pi] * 2 + [MAX_SPEED] * 2 + [math.pi], dtype=np.float32)


class FlipWalkerEnv(gym.Env):
    """The twin as a Gymnasium environment; see the module docstring for spaces, reward and ending."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": GAIT_HZ}

    def __init__(self, design: Design = MODEL_L, terrain: str = "floor", max_episode_steps: int = 500,
                 arena: float = 3.0, fall: float = 0.05, render_mode: str | None = None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: allowed None or 'rgb_array'")
        if not (isinstance(max_episode_steps, int) and max_episode_steps > 0):
            raise ValueError(f"max_episode_steps {max_episode_steps!r}: allowed an integer > 0")
        self.render_mode = render_mode
        self.twin = Twin(design=design, terrain=terrain, seed=0)
        self.design, self.max_episode_steps, self.arena, self.fall = design, max_episode_steps, arena, fall
        self.steps_per_tick = self.twin.steps_in(1.0 / GAIT_HZ)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.observation_space = spaces.Box(-HIGH, HIGH, dtype=np.float32)
        self._steps, self._ended, self._start, self._clock0 = 0, True, (0.0, 0.0, 0.0), 0.0

    def _obs(self):
        t = self.twin
        (acc_a, gyro_a), (acc_b, gyro_b) = t.imu("a"), t.imu("b")
        bend = math.remainder(tilt(acc_b) - tilt(acc_a), 2.0 * math.pi)
        obs = np.array(acc_a + gyro_a + acc_b + gyro_b + (t.leg_angle("a"), t.leg_angle("b"))
                       + t.wheel_speeds() + (bend,), dtype=np.float32)
        np.clip(obs[:12], -HIGH[:12], HIGH[:12], out=obs[:12])  # the IMU saturates at its full scale
        return obs

    def _info(self, centroid):
        return {"centroid": centroid, "energy_j": self.twin.power.energy,
                "time_s": self.twin.now() - self._clock0}  # since the episode's reset

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Back to the settled initial pose; the twin's noise seed comes from the env's seeded generator."""
        super().reset(seed=seed)
        self.twin.reset(seed=int(self.np_random.integers(2**31 - 1)))
        self._steps, self._ended = 0, False
        self._start, self._clock0 = self.twin.centroid(), self.twin.now()
        return self._obs(), self._info(self._start)

    def _targets(self, action):
        """Validate `action` fully before anything moves; returns (leg a, leg b, left, right) in SI."""
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"action {action!r}: expected 4 numbers in [-1, 1]") from None
        if a.shape != (4,):
            raise ValueError(f"action of shape {a.shape}: expected (4,) = leg a, leg b, wheel left, wheel right")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action {a.tolist()}: every entry must be finite")
        if np.any(np.abs(a) > 1.0):
            raise ValueError(f"action {a.tolist()}: every entry must lie in [-1, 1]")
        limit = self.twin.leg_limit  # |a| <= 1, so |a * limit| <= limit exactly: nothing to clip
        return a[0] * limit, a[1] * limit, a[2], a[3]

    def step(self, action):
        if self._ended:
            raise RuntimeError("the episode has ended: call reset() first")
        leg_a, leg_b, left, right = self._targets(action)
        t = self.twin
        x0, e0 = self.twin.centroid()[0], t.power.energy
        t.set_leg("a", float(leg_a))
        t.set_leg("b", float(leg_b))
        t.set_wheels(float(left), float(right))
        self._steps += 1
        try:
            t.step(self.steps_per_tick)
        except SimulationError as e:
            self._ended = True
            return self._obs_safe(), 0.0, True, False, {"error": str(e)}
        centroid = self.twin.centroid()
        x, y, z = centroid
        cost = ENERGY_WEIGHT * (t.power.energy - e0) / (self.design.mass * G)
        reward = float(x - x0 - cost)
        sx, sy, sz = self._start
        terminated = abs(x - sx) > self.arena or abs(y - sy) > self.arena or z < sz - self.fall
        truncated = not terminated and self._steps >= self.max_episode_steps
        self._ended = terminated or truncated
        return self._obs(), reward, terminated, truncated, self._info(centroid)

    def _obs_safe(self):
        """The observation after a divergence: zeros where the state is not finite."""
        return np.nan_to_num(self._obs(), nan=0.0, posinf=0.0, neginf=0.0)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self.twin.camera_frame()

    def close(self):
        """Free the camera's GL context (OSMesa would otherwise complain when Python shuts down)."""
        self.twin.close_cameras()


gym.register(id="FlipWalker-v0", entry_point="flipwalker.envs:FlipWalkerEnv")
