"""Floor 4: a Gymnasium environment over the Twin, "FlipWalker-v1" and "FlipWalker-v0" (registered when this
module is imported, with max_episode_steps = MAX_EPISODE_STEPS: `gymnasium.make` adds the TimeLimit, and
`make_vec` works). v1 builds the robot on the shipped calibration (sim.profile.DEFAULT, the presets' default
everywhere); v0 keeps the datasheet twin it was published with, so results on v0 stay reproducible.

Action, four numbers in [-1, 1]: the leg targets of segments a and b (times the servo's limit, +-135 deg
for the DS3225) and the left and right wheel duties. Held for one gait tick (gait.GAIT_DT, 20 ms).
An action outside the box is clipped to it, as Gymnasium's MuJoCo environments do (there MuJoCo clamps
the controls to their ranges); one of the wrong shape or not finite raises ValueError and moves nothing.

Observation, 17 float32, only what the robot itself senses (the Body interface), so a policy learnt here
needs nothing the ESP32 lacks:
    0-2   segment a accelerometer, m/s^2      3-5   segment a gyro, rad/s
    6-8   segment b accelerometer, m/s^2      9-11  segment b gyro, rad/s
    12-13 leg angles a, b, rad                14-15 wheel speeds left, right, rad/s
          (as the robot senses them, the Twin's default: the servos' open-loop estimate, and the duties'
          estimate without wheel encoders; see sim/twin.py)
    16    joint bend, rad in [-pi, pi]: b's pitch less a's, each from its accelerometer (gravity
          direction, gait.estimator.tilt) as the robot would estimate it; 0 flat, +-pi stacked.
IMU readings carry the twin's seeded bias and noise and saturate at the MPU-6050's widest full scale
(+-16 g, +-2000 deg/s) as the chip does; wheel speeds are bounded by the twin's divergence limit.

Reward per step: forward progress of the robot's centroid (mean of the two segments' centres) along +x, m,
less ENERGY_WEIGHT times the energy drawn from the cell in that step (the twin's power model, idle draw
included) expressed as metres of lift, E / (m g). A gait is rewarded while its cost of transport stays
below 1 / ENERGY_WEIGHT (the paper's flipping and driving CoT, paper.COT, are far below it).

Terminated when the physics diverges (SimulationError, reason in info["error"]) or the centroid falls
`fall` m below where it started (off an edge: the episode's end). Truncated when the centroid leaves the
arena (|x| or |y| beyond `arena` m of the start: the walk could go on, we stop watching) and, through the
registered TimeLimit, after max_episode_steps.

reset(seed=...) is reproducible: the same seed gives the same terrain (a seeded one such as rocks or
marble gets new stones from each seed) and the same observations bit for bit; reset() without a seed keeps
the terrain and draws new sensor noise. reset(options={"terrain": name, "model": "S" | "L" | Design})
changes the ground or the robot from that episode on. With spread=True every reset draws a physical robot
(sim.trials: frictions, masses, servo and motor spread, start heading, each from its documented range) from
the env's seeded generator and builds a twin of it: domain randomization for a policy that must work on a
robot it was not trained on (info["trial"] says which; a rebuild costs about one compile of the model).

render_mode "rgb_array" returns the onboard camera (segment a's) by default, or with camera="chase" a
third-person camera following the robot, uint8 (height, width, 3), 320 x 240 unless width/height say
otherwise. render_mode "human" opens the passive MuJoCo viewer and keeps each step to real time; it needs
a desktop display (RuntimeError at construction without one).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from flipwalker.design.flipping import G
from flipwalker.design.params import MODEL_L, PRESETS, Design
from flipwalker.gait import GAIT_DT
from flipwalker.gait.estimator import tilt
from flipwalker.sim import SimulationError, Twin
from flipwalker.sim.terrain import terrain_xml
from flipwalker.sim.profile import DEFAULT
from flipwalker.sim.physics import MAX_SPEED
from flipwalker.sim.loop import GaitLoop
from flipwalker.sim.views import ChaseCamera, PacedViewer, has_display

MAX_EPISODE_STEPS = 500  # gait ticks per episode (10 s of body time), the registered TimeLimit
CAMERAS = ("onboard", "chase")
ENERGY_WEIGHT = 0.01
"""Reward per metre of lift-equivalent energy: 1 / ENERGY_WEIGHT is the break-even cost of transport."""

ACC_RANGE, GYRO_RANGE = 16.0 * G, math.radians(2000.0)  # MPU-6050 full scale, m/s^2 and rad/s
HIGH = np.array([ACC_RANGE] * 3 + [GYRO_RANGE] * 3 + [ACC_RANGE] * 3 + [GYRO_RANGE] * 3
                + [math.pi] * 2 + [MAX_SPEED] * 2 + [math.pi], dtype=np.float32)
IMU_HIGH = HIGH[:12].tolist()  # the first 12: both IMUs' full scales, as the observation's float32 bounds


class FlipWalkerEnv(gym.Env):
    """The twin as a Gymnasium environment; see the module docstring for spaces, reward and ending.

    ## Arguments
    Given to `gymnasium.make("FlipWalker-v0", terrain="rocks", ...)` or to the class:

    | Parameter     | Type            | Default     | Description                                                            |
    | ------------- | --------------- | ----------- | ---------------------------------------------------------------------- |
    | `design`      | **Design**      | `MODEL_L`   | the robot (flipwalker.design.params; reset's options={"model"} too)     |
    | `terrain`     | **str**         | `"floor"`   | the ground, a name of flipwalker.sim.terrain.TERRAINS                  |
    | `arena`       | **float**       | `3.0`       | m from the start, in x or y, past which the episode is truncated       |
    | `fall`        | **float**       | `0.05`      | m the centroid may drop below its start before the episode terminates |
    | `render_mode` | **str or None** | `None`      | "rgb_array" (the camera's frames) or "human" (the MuJoCo viewer)       |
    | `camera`      | **str**         | `"onboard"` | what rgb_array shows: "onboard" (segment a's) or "chase"               |
    | `width`       | **int**         | `320`       | rgb_array frame width, px (up to 640)                                  |
    | `height`      | **int**         | `240`       | rgb_array frame height, px (up to 480)                                 |
    | `calibration` | **str or dict** | `None`      | the robot's calibration profile: a file, a shipped name or factors     |
    |               |                 |             | (flipwalker.sim.profile; None: the datasheet twin; v1 gives "paper")   |
    | `spread`      | **bool**        | `False`     | each reset draws a physical robot around that profile (sim.trials)    |

    ## Checking
    `gymnasium.utils.env_checker.check_env` opens every declared render mode, "human" too, which needs a
    desktop display: without one call `check_env(env.unwrapped, skip_render_check=True)`.

    ## Version History
    * v1: v0's spaces, reward and episodes on the shipped calibration profile (`calibration="paper"`, the
      profile the CLI and the server build the presets on): the fitted frictions, servo and wheel motors (its
      leg sweep and operator are the gait's: the policy commands the legs itself).
    * v0: the first version (flipwalker 0.1.0): 4 actions, 17 sensed observations, progress less energy as the
      reward, 500 steps (10 s of body time) per episode; the datasheet twin (`calibration=None`).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": round(1.0 / GAIT_DT)}

    def __init__(self, design: Design = MODEL_L, terrain: str = "floor", arena: float = 3.0, fall: float = 0.05,
                 render_mode: str | None = None, camera: str = "onboard", width: int = 320, height: int = 240,
                 calibration: str | dict | None = None, spread: bool = False):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode {render_mode!r}: allowed None, 'human' or 'rgb_array'")
        if camera not in CAMERAS:
            raise ValueError(f"camera {camera!r}: allowed {' or '.join(map(repr, CAMERAS))}")
        if not (0 < width <= 640 and 0 < height <= 480):
            raise ValueError(f"frame {width} x {height}: allowed up to 640 x 480 px")
        if render_mode == "human" and not has_display():
            raise RuntimeError("render_mode='human' needs a desktop display (DISPLAY is not set); "
                               "use render_mode='rgb_array'")
        self.profile, self.spread, self.trial = _profile(calibration), bool(spread), None
        self.render_mode, self.camera, self.size = render_mode, camera, (width, height)
        self.arena, self.fall = arena, fall
        self._views = {}  # "chase" -> ChaseCamera, "human" -> PacedViewer, made on first use
        self._build(design, terrain, 0)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.observation_space = spaces.Box(-HIGH, HIGH, dtype=np.float32)
        self._ended, self._start, self._clock0 = True, (0.0, 0.0, 0.0), 0.0

    def _build(self, design, terrain, terrain_seed, trial=None):
        """A fresh Twin of `design` (the drawn robot `trial`, None: the mean one) on `terrain` laid out from
        `terrain_seed` (the old one's views closed)."""
        twin = Twin(design=design, terrain=terrain, seed=terrain_seed, trial=trial, profile=self.profile)  # an
        # unknown terrain raises
        if hasattr(self, "twin"):
            self._close_views()
        self.twin, self.design, self.terrain_seed = twin, design, terrain_seed
        self.loop = GaitLoop(twin)  # the agent is the controller: it sets the actuators before each tick

    @property
    def dt(self) -> float:
        """Simulated seconds per step (one gait tick), as Gymnasium's MuJoCo environments give theirs."""
        return self.loop.period

    def _obs(self):
        t = self.twin
        (acc_a, gyro_a), (acc_b, gyro_b) = t.imu("a"), t.imu("b")
        bend = math.remainder(tilt(acc_b) - tilt(acc_a), 2.0 * math.pi)
        imu = [min(high, max(-high, v)) for v, high in zip(acc_a + gyro_a + acc_b + gyro_b, IMU_HIGH)]  # the IMU
        # saturates at its full scale (in Python: a numpy clip of 12 values costs more than the list)
        return np.array(imu + [t.leg_angle("a"), t.leg_angle("b"), *t.wheel_speeds(), bend], dtype=np.float32)

    def _info(self, centroid):
        return {"centroid": centroid, "energy_j": self.twin.power.energy,
                "time_s": self.twin.now() - self._clock0}  # since the episode's reset

    def _reset_info(self, centroid):
        info = self._info(centroid)
        if self.spread:
            info["trial"] = dict(self.trial)  # the robot this episode runs
        return info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Back to the settled initial pose; a seed (or options) lays the ground out afresh, see the module
        docstring. The twin's noise seed comes from the env's seeded generator."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"terrain", "model"})
        if unknown:
            raise ValueError(f"reset options {', '.join(unknown)}: allowed 'terrain' and 'model'")
        design = _design(options.get("model", self.design))
        terrain = options.get("terrain", self.twin.terrain)
        terrain_seed = self.terrain_seed
        if seed is not None:
            terrain_seed = int(self.np_random.integers(2**31 - 1)) if _seeded(terrain) else 0
        if self.spread:  # a new robot every episode
            from flipwalker.sim.trials import draw

            self.trial = draw(int(self.np_random.integers(2**31 - 1)))
            self._build(design, terrain, terrain_seed, self.trial)
        elif (design, terrain, terrain_seed) != (self.design, self.twin.terrain, self.terrain_seed):
            self._build(design, terrain, terrain_seed)
        self.twin.reset(seed=int(self.np_random.integers(2**31 - 1)), rewind=True)  # an episode is a new world:
        # bit for bit the same for the same seed (the clock running on rounds each step's time differently)
        self._ended = False
        self._start, self._clock0 = self.twin.centroid(), self.twin.now()
        self._here = self._start  # where the last step (or the reset) left the robot: the next step's x0
        if self.render_mode == "human":
            self._human().clock.restart()
            self.render()
        return self._obs(), self._reset_info(self._start)

    def _targets(self, action):
        """Validate `action` fully before anything moves, clip it to the box; returns (leg a, leg b, left,
        right) in SI."""
        if isinstance(action, np.ndarray) and action.shape == (4,) and action.dtype.kind in "fi":
            values = action.tolist()  # what an agent gives: no conversion needed
        else:
            try:
                a = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"action {action!r}: expected 4 numbers in [-1, 1]") from None
            if a.shape != (4,):
                raise ValueError(f"action of shape {a.shape}: expected (4,) = leg a, leg b, wheel left, wheel right")
            values = a.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"action {values}: every entry must be finite")
        a0, a1, a2, a3 = (min(1.0, max(-1.0, v)) for v in values)  # into the box
        limit = self.twin.leg_limit  # |a| <= 1, so |a * limit| <= limit exactly
        return a0 * limit, a1 * limit, a2, a3

    def step(self, action):
        if self._ended:
            raise RuntimeError("the episode has ended: call reset() first")
        leg_a, leg_b, left, right = self._targets(action)
        t = self.twin
        x0, e0 = self._here[0], t.power.energy
        t.set_leg("a", leg_a)
        t.set_leg("b", leg_b)
        t.set_wheels(left, right)
        try:
            self.loop.tick()
        except SimulationError as e:
            self._ended = True
            return self._obs_safe(), 0.0, True, False, {"error": str(e)}
        centroid = self._here = self.twin.centroid()
        x, y, z = centroid
        cost = ENERGY_WEIGHT * (t.power.energy - e0) / (self.design.mass * G)
        reward = float(x - x0 - cost)
        sx, sy, sz = self._start
        terminated = z < sz - self.fall
        truncated = not terminated and (abs(x - sx) > self.arena or abs(y - sy) > self.arena)
        self._ended = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return self._obs(), reward, terminated, truncated, self._info(centroid)

    def _obs_safe(self):
        """The observation after a divergence: zeros where the state is not finite."""
        return np.nan_to_num(self._obs(), nan=0.0, posinf=0.0, neginf=0.0)

    def _human(self):
        if "human" not in self._views:
            self._views["human"] = PacedViewer(self.twin)
        return self._views["human"]

    def render(self):
        if self.render_mode == "human":
            self._human().sync()
            return None
        if self.render_mode != "rgb_array":
            return None
        if self.camera == "onboard":
            return self.twin.camera_frame(*self.size)
        if "chase" not in self._views:
            self._views["chase"] = ChaseCamera(self.twin, *self.size)
        return self._views["chase"].frame()

    def _close_views(self):
        for view in self._views.values():
            view.close()
        self._views = {}
        self.twin.close_cameras()

    def close(self):
        """Free the cameras' GL contexts (OSMesa would otherwise complain when Python shuts down) and the
        viewer."""
        self._close_views()


def _design(model) -> Design:
    """A Design from reset's "model" option: a Design, or the name of a Table 1 preset (S or L)."""
    if isinstance(model, Design):
        return model
    design = PRESETS.get(model.upper()) if isinstance(model, str) else None
    if design is None:
        raise ValueError(f"model {model!r}: allowed 'S', 'L' (Table 1) or a flipwalker Design")
    return design


def _profile(calibration) -> dict | None:
    """The profile's factors from the `calibration` argument: None, a file or shipped name, or factors."""
    from flipwalker.sim import profile

    if calibration is None:
        return None
    if isinstance(calibration, str):
        return profile.load(calibration)
    if not isinstance(calibration, dict):
        raise ValueError(f"calibration {calibration!r}: a profile file, a shipped name or a dict of factors")
    profile.check(calibration)
    return dict(calibration)


def _seeded(terrain) -> bool:
    """Whether `terrain`'s layout depends on its seed (rocks and marble do; a plain floor does not)."""
    return terrain_xml(terrain, 1) != terrain_xml(terrain, 2)


gym.register(id="FlipWalker-v0", entry_point="flipwalker.envs:FlipWalkerEnv", max_episode_steps=MAX_EPISODE_STEPS)
gym.register(id="FlipWalker-v1", entry_point="flipwalker.envs:FlipWalkerEnv", max_episode_steps=MAX_EPISODE_STEPS,
             kwargs={"calibration": DEFAULT})
