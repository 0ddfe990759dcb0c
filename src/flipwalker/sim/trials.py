"""Trials that differ: a seed draws the robot's uncertain physical parameters from their ranges.

The twin's datasheet robot is one robot; the prototype is one of many a build gives. `draw(seed)` picks one
of them (every parameter uniform in its range, from a stream of its own, so the sensor noise of the same
seed is unchanged) and `apply` builds it into a compiled model before the twin settles: frictions, segment
masses and centres of mass, each servo's torque and speed, each wheel motor's speed, and the heading the
operator sets it down at. `NOMINAL` is the mean robot (every factor 1, every offset 0): the datasheet twin,
bit for bit. Ranges and sources: PARAMETERS and docs/calibration.md.
"""

import math
from dataclasses import dataclass

import numpy as np

STREAM = 20261223  # the spawn key of the parameters' random stream (the noise draws from the bare seed)


@dataclass(frozen=True)
class Uncertain:
    """One parameter: a factor (or, `offset`, an addition in SI) drawn uniform in [low, high]; why that range."""

    name: str
    low: float
    high: float
    source: str
    offset: bool = False

    @property
    def nominal(self) -> float:
        return 0.0 if self.offset else 1.0


_SERVO = "DS3225 datasheet: stall 2.06 N m (4.8-5 V) and 0.13-0.15 s/60 deg give unit spreads of about +-10 %"
_MOTOR = "yellow TT gearmotors: 1:48 units of one batch differ by about +-10 % in no-load speed (datasheets " \
         "quote 200 +-10 % rpm at 6 V)"
PARAMETERS = (
    Uncertain("friction", 0.8, 1.2, "the robot's contact frictions (PLA shell 0.35, legs 0.6, TPU tyres 0.9) are "
              "handbook figures for clean surfaces; dust and wear move dry friction by +-20 %"),
    Uncertain("mass_a", 0.97, 1.03, "segment a's mass: Table 1's total is weighed; the split between segments and "
              "print infill vary by about 3 %"),
    Uncertain("mass_b", 0.97, 1.03, "segment b's mass, as segment a's"),
    Uncertain("com_a", -0.003, 0.003, "segment a's centre of mass along its length, m: the cell, boards and wires "
              "sit within a few mm of where the model puts them", offset=True),
    Uncertain("com_b", -0.003, 0.003, "segment b's centre of mass, as segment a's", offset=True),
    Uncertain("servo_torque_a", 0.9, 1.1, _SERVO),
    Uncertain("servo_torque_b", 0.9, 1.1, _SERVO),
    Uncertain("servo_speed_a", 0.9, 1.1, _SERVO),
    Uncertain("servo_speed_b", 0.9, 1.1, _SERVO),
    Uncertain("wheel_left", 0.9, 1.1, _MOTOR),
    Uncertain("wheel_right", 0.9, 1.1, _MOTOR),
    Uncertain("heading", -math.radians(2.0), math.radians(2.0), "the heading the operator sets the robot down at, "
              "rad: by eye along a line, within about 2 degrees", offset=True),
)
NOMINAL = {p.name: p.nominal for p in PARAMETERS}


def draw(seed: int) -> dict:
    """One robot of the build: every parameter drawn uniform in its range from `seed`'s own stream."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(STREAM,)))
    return {p.name: float(rng.uniform(p.low, p.high)) for p in PARAMETERS}


def check(trial: dict) -> None:
    """Raise ValueError unless `trial` names every parameter once, each within its range."""
    known = {p.name: p for p in PARAMETERS}
    if set(trial) != set(known):
        raise ValueError("a trial names %s; expected %s" % (", ".join(sorted(trial)), ", ".join(sorted(known))))
    for name, value in trial.items():
        p = known[name]
        if not (isinstance(value, (int, float)) and p.low - 1e-12 <= value <= p.high + 1e-12):
            raise ValueError(f"trial {name} = {value!r}: allowed {p.low:g} to {p.high:g}")


def build(model, prefix: str, trial: dict | None = None, profile: dict | None = None) -> None:
    """Build the robot named `prefix` into the compiled `model` before anything reads it: the calibration
    `profile` (sim.profile) moves the mean robot, then `trial` (draw) picks one robot around it."""
    import mujoco

    from flipwalker.sim import profile as profiles

    if profile:
        profiles.apply(model, prefix, profile)
    if trial is not None:
        apply(model, prefix, trial)
    if profile or trial is not None:
        mujoco.mj_setConst(model, mujoco.MjData(model))  # derived quantities (e.g. body masses' sums) follow


def apply(model, prefix: str, trial: dict) -> None:
    """Build `trial` into the compiled `model` for the robot named `prefix` (build runs mj_setConst after)."""
    import mujoco

    from flipwalker.sim.profile import colliding_parts, scale_servo

    check(trial)
    for g, _ in colliding_parts(model, prefix):
        model.geom_friction[g, 0] *= trial["friction"]
    for s in "ab":
        body = model.body(prefix + s).id
        model.body_mass[body] *= trial["mass_" + s]
        model.body_inertia[body] *= trial["mass_" + s]
        model.body_ipos[body, 0] += trial["com_" + s]
        scale_servo(model, prefix, s, trial["servo_torque_" + s], trial["servo_speed_" + s])
    for side in ("left", "right"):
        motor = model.actuator(prefix + "wheel_" + side).id
        model.actuator_biasprm[motor, 2] /= trial["wheel_" + side]  # the back-EMF slope: no-load speed scales
    q = model.jnt_qposadr[model.joint(prefix + "a_free").id] + 3
    turn = np.array([math.cos(trial["heading"] / 2), 0.0, 0.0, math.sin(trial["heading"] / 2)])
    rotated = np.zeros(4)
    mujoco.mju_mulQuat(rotated, turn, model.qpos0[q:q + 4].copy())
    model.qpos0[q:q + 4] = rotated
