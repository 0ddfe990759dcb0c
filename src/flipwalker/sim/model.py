"""MJCF of a FlipWalker generated from a Design, menagerie style: `robot_xml` apart from `scene_xml`.

Geometry the paper leaves open, chosen to agree with what it gives (see docs/paper-errata.md):
- A segment is a slab of thickness t = r + R (so the two interface centres, stacked, are the paper's
  |AB| = 32 mm apart) with half-round ends of radius t/2 (capsules across the core's width) whose
  centres, the interface centres, lie on the mid-plane e = l/2 - t/2 from the segment centre. Two such
  circles roll on each other: the cable joint (flipwalker.sim.joint).
- The servo axis C sits d behind the FRONT interface centre, on the mid-plane; its two legs (length L,
  rounded tip) run in side channels under the top plate, folded toward the rear at angle 0. Positive angles
  swing the tips out of the bottom face. A leg touches the ground and the other segment's shell, never its
  own segment nor the other segment's legs (a robot would offset them sideways; the model never lets
  legs meet).
- Segment "a" carries two TT gearmotor wheels on an axle across the robot (track from the Design) just
  ahead of its centre of mass, protruding 3 mm below its bottom face, and the onboard camera.

These primitives are the collision geoms (group 3, hidden by default; orange and black: SHELL_RGBA, LEG_RGBA,
TYRE_RGBA). What every render shows is sim.visual's look over them, massless and touching nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker.design.params import PLATE_MASS, Design
from flipwalker.gait import GAIT_DT
from flipwalker.sim import ribbon, visual
from flipwalker.sim.contacts import (CORE_A, CORE_B, ENDS_A, ENDS_B, FLOOR, LEGS_A, LEGS_B, PLATE_A, PLATE_B, SHEET,
                                     SHELL_FRICTION, WHEELS, contact)
from flipwalker.sim.loop import whole_steps
from flipwalker.sim.power import tt_motor
from flipwalker.sim.profile import mechanism

STEP_VARIABLE = "FLIPWALKER_PHYSICS_STEP"  # s; a step that divides the 20 ms gait tick, for every process of a run


def step_error(step: float):
    """Why `step` (s) cannot be the twin's physics step, or None: 0.2-5 ms, and a whole number of them per gait tick
    (the loop steps whole steps: sim.loop.whole_steps)."""
    if math.isfinite(step) and 0.0002 <= step <= 0.005 and whole_steps(GAIT_DT, step) is not None:
        return None
    return (f"a physics step in seconds, 0.2-5 ms, that divides the {1e3 * GAIT_DT:g} ms gait tick "
            "(0.001, 0.002, 0.0025, 0.004, 0.005)")


def _step_from_environment(default: float) -> float:
    """The physics step FLIPWALKER_PHYSICS_STEP names (s), or `default`: spawned workers inherit the environment,
    so a report's or a fit's every process steps alike. A bad one ends the process with one line."""
    import os

    text = os.environ.get(STEP_VARIABLE)
    if text is None:
        return default
    try:
        step = float(text)
    except ValueError:
        step = math.nan
    reason = step_error(step)
    if reason:
        raise SystemExit(f"{STEP_VARIABLE}={text!r}: {reason}")  # at import: one line, no traceback
    return step


TIMESTEP = _step_from_environment(0.005)  # s: 4 steps per 50 Hz gait tick, for speed (2.5 ms ran the walk 1.6x
# slower); not converged for the climbs and the flipping CoT, which 1 ms is (benchmarks/convergence.py): a profile
# says the step it was fitted at and runs only at it (sim.profile.load; `paper-1ms`: FLIPWALKER_PHYSICS_STEP=0.001)
FLEX_TIMESTEP = 0.001  # s, where the legs bend (_flexure): the walk's flips converge by 1 ms (as at 0.5 ms: L k 1.5,
# S k 1.5 and 2.57), while at 5 ms a bending leg's push against the other segment stalls (Model S, k 8-32) or
# drops the flip (L, k 1.5, also at 2.5 ms); the discrete integrator damps what it steps over, by about h k
INTEGRATOR = "discrete"  # implicit damping and the constraint solve in one step, and no clamp of solref
# to twice the step, so the cable can be stiffer than the step (implicitfast at 5 ms: 1.5 mm joint error)
EQUALITY_SOLREF = 0.001  # s, the cable equalities' time constant: joint error 0.18 mm (2.5 ms: 0.75 mm)
CONTACT_SOLREF = 0.01  # s, contacts (5 ms let Model S's top segment fall back in step 4)
CABLE_SOLIMP = "0.99 0.995 0.001"  # a near-rigid cable: half the joint error of "0.95 0.99 0.001"
# (one robot is one constraint island: <flag island="disable"> skips the island search, same physics)
# Friction: elliptic cones (pyramids turn a skid turn ~20 % slower and, with impratio 10, move the cable
# pivot at landing instead of at the push); impratio 1 is ~10 % faster than 10 and lets a robot on a
# 10 degree slope creep 0.4 mm/s instead of 0.04 mm/s (walk and drive figures unchanged within 1 %)
LINK_MASS = 0.001  # kg, the joint's massless-in-spirit link
WHEEL_MASS = 0.018  # kg, one TT wheel with tyre
LEG_PAIR_MASS = 0.024  # kg, two carbon-fibre PLA legs and the horn
WHEEL_WIDTH = 0.026  # m, TT tyre
PLATE_SHEET = 0.001  # m, the contact plate's thickness (Design.plate): a flexible polypropylene sheet
WHEEL_DROP = 0.003  # m, how far the wheels reach below segment a's bottom face
SERVO_KP = 40.0  # N m / rad, DS3225 position loop gain (reaches stall torque at 3 degrees of error)
SERVO_ARMATURE = 0.002  # kg m^2, rotor inertia reflected through the gearbox (estimate)
MOTOR_ARMATURE = 0.0005  # kg m^2, TT motor rotor through 1:48
SHELL_RGBA, LEG_RGBA, TYRE_RGBA = "0.85 0.55 0.2 1", "0.15 0.15 0.15 1", "0.1 0.1 0.1 1"  # collision geoms


@dataclass(frozen=True)
class Geometry:
    """Derived dimensions of one segment, m (segment frame: x forward, y left, z up, origin at centre)."""

    length: float
    width: float
    thickness: float
    end_radius: float
    e: float  # interface centre offset from the segment centre
    servo_x: float  # servo axis C
    leg_y: float  # lateral position of the legs
    leg_radius: float
    channel: float
    core_half_width: float
    plate: float  # top plate thickness
    wheel_x: float
    wheel_z: float


def geometry(design: Design) -> Geometry:
    """The segment geometry of `design` (see the module docstring for the choices)."""
    t = design.r + design.R
    rho = t / 2.0
    e = design.segment_length / 2.0 - rho
    channel = max(2.0 * design.leg_tip_radius + 0.002, 0.010)
    core = design.width / 2.0 - channel
    return Geometry(
        length=design.segment_length, width=design.width, thickness=t, end_radius=rho, e=e,
        servo_x=e - design.servo_offset, leg_y=design.width / 2.0 - channel / 2.0,
        leg_radius=min(0.0035, channel / 4.0), channel=channel, core_half_width=core,
        plate=min(0.003, rho / 4.0), wheel_x=0.2 * e,
        wheel_z=-rho - WHEEL_DROP + design.wheel_radius)


def _f(*values: float) -> str:
    return " ".join("%.9g" % v for v in values)


def _box_inertia(m: float, a: float, b: float, c: float) -> str:
    return _f(m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)


def _geom(name: str, cls: str, bits: int, shape: str, mass: str = "", also: int = 0) -> str:
    """A collision geom (class `cls`, COLLISION_GROUP, colliding by `bits`, and touching what bears `also`
    too); what is seen is sim.visual's."""
    return f'<geom name="{name}" class="{cls}" {contact(bits, also)} {shape}{mass}/>'


def _flexure(name: str, profile: dict | None) -> str:
    """The joint that lets segment `name`'s printed legs bend, where `profile` names leg_stiffness (sim.profile):
    a hinge on the servo's axis after the servo's own, so the horn turns by the servo's angle and the legs by
    that and their bend: one rigid leg on a spring of k = 3 E I / L at its root has a tip-loaded cantilever's
    tip deflection; the two legs side by side bend as one, 2 k and 2 c. "" (rigid legs) where it is absent."""
    k, c = mechanism(profile, "leg_stiffness"), mechanism(profile, "leg_damping")
    if k is None:
        if c is not None:
            raise ValueError("calibration leg_damping needs leg_stiffness: it damps the legs' flexure")
        return ""
    return f'<joint name="{name}_flex" type="hinge" axis="0 -1 0" stiffness="{_f(2 * k)}" damping="{_f(2 * (c or 0))}"/>'


def _timestep(profile: dict | None) -> float:
    """The physics' step: TIMESTEP, or FLEX_TIMESTEP where the legs bend (_flexure)."""
    return TIMESTEP if mechanism(profile, "leg_stiffness") is None else FLEX_TIMESTEP


def _segment(name: str, design: Design, g: Geometry, mass: float, plate: int, core: int, ends: int,
             legs: int, profile: dict | None) -> str:
    """Geoms, servo, legs (bending as `profile` says: _flexure) and IMU of one segment (inside its <body>)."""
    L, tip = design.leg_length, design.leg_tip_radius
    core_h = g.end_radius - g.plate / 2.0
    end_half = max(g.core_half_width - g.end_radius, 0.001)  # capsule: its caps end at the core's side
    spread = SHEET if design.plate else 0  # a leg pushes the flexible plate, which spreads its load
    legs_xml = []
    for side, y in (("l", g.leg_y), ("r", -g.leg_y)):
        legs_xml.append(
            _geom(f"{name}_leg_{side}", "leg", legs,
                  f'type="capsule" fromto="{_f(0, y, 0, -(L - tip), y, 0)}" size="{_f(g.leg_radius)}"',
                  also=spread) + "\n          "
            + _geom(f"{name}_tip_{side}", "leg", legs, f'type="sphere" pos="{_f(-(L - tip), y, 0)}" size="{_f(tip)}"',
                    also=spread))
    leg_inertia = _box_inertia(LEG_PAIR_MASS, L, 2 * g.leg_y, 0.006)
    return f"""
        <inertial pos="0 0 0" mass="{_f(mass)}" diaginertia="{_box_inertia(mass, g.length, g.width, g.thickness)}"/>
        {_geom(name + "_core", "shell", core,
               f'type="box" pos="{_f(0, 0, -g.plate / 2)}" size="{_f(g.e, g.core_half_width, core_h)}"')}
        {_geom(name + "_plate", "shell", plate,
               f'type="box" pos="{_f(0, 0, g.end_radius - g.plate / 2)}" size="{_f(g.e, g.width / 2, g.plate / 2)}"')}
        {_geom(name + "_front", "shell", ends,
               f'type="capsule" pos="{_f(g.e, 0, 0)}" zaxis="0 1 0" size="{_f(g.end_radius, end_half)}"')}
        {_geom(name + "_rear", "shell", ends,
               f'type="capsule" pos="{_f(-g.e, 0, 0)}" zaxis="0 1 0" size="{_f(g.end_radius, end_half)}"')}
        {visual.segment(g)}
        <site name="imu_{name}" pos="0 0 0" size="0.004"/>
        <body name="{name}_legs" pos="{_f(g.servo_x, 0, 0)}">
          <inertial pos="{_f(-L / 2, 0, 0)}" mass="{_f(LEG_PAIR_MASS)}" diaginertia="{leg_inertia}"/>
          <joint name="{name}_servo" class="servo"/>{_flexure(name, profile)}
          {legs_xml[0]}
          {legs_xml[1]}
          {visual.legs(design, g)}
        </body>{_sheet(name, g) if design.plate else ""}"""


def _sheet(name: str, g: Geometry) -> str:
    """The contact plate under a segment's bottom face (Design.plate): a thin sheet as wide as the segment
    and as long as its flat, touching the ground only (its own body, so its mass counts)."""
    shape = f'type="box" size="{_f(g.e, g.width / 2, PLATE_SHEET / 2)}"'
    return f"""
        <body name="{name}_sheet" pos="{_f(0, 0, -g.end_radius - PLATE_SHEET / 2)}">
          <geom name="{name}_sheet" class="shell" contype="{SHEET}" conaffinity="{FLOOR}" {shape} mass="{_f(PLATE_MASS)}"/>
          {visual.sheet(g, PLATE_SHEET)}
        </body>"""


def robot_xml(design: Design, profile: dict | None = None) -> str:
    """The robot alone (no floor, no light): include it from a scene. `profile` (sim.profile): the
    calibration, whose structural mechanisms change the MJCF (None, or none named: the datasheet twin's)."""
    g = geometry(design)
    ribbons = ribbon.chosen(profile)
    seg = design.segment_mass
    sheet = PLATE_MASS if design.plate else 0.0
    mass_a = seg - LEG_PAIR_MASS - 2 * WHEEL_MASS - sheet
    mass_b = seg - LEG_PAIR_MASS - LINK_MASS - sheet
    if mass_a <= 0 or mass_b <= 0:
        raise ValueError("design mass %.3f kg is too small for legs and wheels" % design.mass)
    rho, e = g.end_radius, g.e
    tau, omega = design.servo_stall_torque, design.servo_no_load_speed
    limit = design.theta_max
    stop = limit + math.radians(5.0)
    rw = design.wheel_radius
    camera = (e + rho * 0.6, 0, rho * 0.5)  # inside the front rounded end, looking forward
    tt_tau, tt_w0, _ = tt_motor()
    # the home keyframe's qpos in the model's joint order: a's free joint (level, its centre rho + WHEEL_DROP
    # above the ground), then a's servo (and its legs' flexure), the two wheels, the cable hinge, b's hinge and
    # b's servo (and flexure), all at 0 (the ribbon joint: b's slides and hinge in place of the two hinges)
    flexed = mechanism(profile, "leg_stiffness") is not None
    home = _f(0, 0, rho + WHEEL_DROP, 1, *[0] * (9 + (1 if ribbons else 0) + (2 if flexed else 0)))
    b = _segment("b", design, g, mass_b, PLATE_B, CORE_B, ENDS_B, LEGS_B, profile)
    if ribbons:
        b_xml, coupling = ribbon.body_xml(e, rho, b, LINK_MASS), ribbon.coupling_xml(e, rho, *ribbons, TIMESTEP)
        wraps_a = "\n      " + ribbon.segment_xml("a", e, rho)
    else:
        b_xml = f"""<body name="cable_link" pos="{_f(-e, 0, 0)}">
        <inertial pos="{_f(-rho, 0, 0)}" mass="{_f(LINK_MASS)}" diaginertia="1e-8 1e-8 1e-8"/>
        <joint name="cable_hinge" type="hinge" axis="0 1 0" damping="0.0005"/>
        <body name="b" pos="{_f(-(2 * rho + e), 0, 0)}">
          <joint name="b_hinge" type="hinge" axis="0 1 0" pos="{_f(e, 0, 0)}"/>
          {b}
        </body>
      </body>"""
        coupling = """<equality>
    <joint name="cable_roll" class="cable" joint1="b_hinge" joint2="cable_hinge" polycoef="0 1 0 0 0"/>
  </equality>"""
        wraps_a = ""
    wheels = []
    for side, y in (("left", design.wheel_track / 2), ("right", -design.wheel_track / 2)):
        wheels.append(f"""
        <body name="wheel_{side}" pos="{_f(g.wheel_x, y, g.wheel_z)}">
          <joint name="wheel_{side}" class="wheel"/>
          {_geom("wheel_" + side, "tyre", WHEELS, f'type="cylinder" zaxis="0 1 0" size="{_f(rw, WHEEL_WIDTH / 2)}"',
                 f' mass="{_f(WHEEL_MASS)}"')}
          {visual.wheel(design, WHEEL_WIDTH)}
        </body>""")
    return f"""<mujoco model="flipwalker_{design.name}">
  <!-- FlipWalker {design.name}: generated by flipwalker.sim.model from its Design. Units SI. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_timestep(profile)!r}" integrator="{INTEGRATOR}" cone="elliptic" impratio="1"
          noslip_iterations="0">
    <flag energy="enable" island="disable"/>
  </option>
  <asset>
    {visual.materials()}
  </asset>
  <default>
    <default class="flipwalker">
      <geom solref="{_f(CONTACT_SOLREF, 1)}" solimp="0.95 0.99 0.001" condim="3"/>
      <default class="collision">
        <geom group="{visual.COLLISION_GROUP}"/>
        <default class="shell">
          <geom friction="{SHELL_FRICTION:g} 0.005 0.0001" rgba="{SHELL_RGBA}"/>
        </default>
        <default class="leg">
          <geom friction="0.6 0.005 0.0001" rgba="{LEG_RGBA}" mass="0"/>
        </default>
        <default class="tyre">
          <geom friction="0.9 0.01 0.001" rgba="{TYRE_RGBA}"/>
        </default>
      </default>
      {visual.defaults()}
      <default class="servo">
        <joint type="hinge" axis="0 -1 0" range="{_f(-stop, stop)}" damping="{_f(tau / omega)}"
               armature="{_f(SERVO_ARMATURE)}" frictionloss="0.01"/>
        <position kp="{_f(SERVO_KP)}" ctrlrange="{_f(-limit, limit)}" forcerange="{_f(-tau, tau)}"/>
      </default>
      <default class="wheel">
        <joint type="hinge" axis="0 1 0" armature="{_f(MOTOR_ARMATURE)}" damping="0"/>
      </default>
    </default>
    <default class="cable">
      <equality solref="{_f(EQUALITY_SOLREF, 1)}" solimp="{CABLE_SOLIMP}"/>
    </default>
  </default>
  <worldbody>
    <body name="a" pos="0 0 {_f(rho + WHEEL_DROP)}" childclass="flipwalker">
      <freejoint name="a_free"/>
      {_segment("a", design, g, mass_a, PLATE_A, CORE_A, ENDS_A, LEGS_A, profile)}
      <camera name="onboard" pos="{_f(*camera)}" xyaxes="0 -1 0 0 0 1" fovy="70"/>
      {visual.wheeled(design, g, camera, WHEEL_WIDTH)}{wraps_a}
      {wheels[0]}
      {wheels[1]}
      {b_xml}
    </body>
  </worldbody>
  {coupling}
  <actuator>
    <position name="servo_a" class="servo" joint="a_servo"/>
    <position name="servo_b" class="servo" joint="b_servo"/>
    <general name="wheel_left" joint="wheel_left" ctrlrange="-1 1" biastype="affine" gainprm="{_f(tt_tau)}"
             biasprm="{_f(0, 0, -tt_tau / tt_w0)}"/>
    <general name="wheel_right" joint="wheel_right" ctrlrange="-1 1" biastype="affine" gainprm="{_f(tt_tau)}"
             biasprm="{_f(0, 0, -tt_tau / tt_w0)}"/>
  </actuator>
  <keyframe>
    <!-- lying flat on its wheels and rounded ends, legs folded, motors off: the pose the twin starts from -->
    <key name="home" qpos="{home}" ctrl="0 0 0 0"/>
  </keyframe>
  <sensor>
    <accelerometer name="acc_a" site="imu_a"/>
    <gyro name="gyro_a" site="imu_a"/>
    <accelerometer name="acc_b" site="imu_b"/>
    <gyro name="gyro_b" site="imu_b"/>
  </sensor>
</mujoco>
"""


def scene_xml(design: Design, terrain: str = "floor", robot_file: str | None = "flipwalker.xml",
              seed: int = 0) -> str:
    """A scene that includes the robot file (None: no robot, sim.physics.world_model attaches them): light, sky, and the
    terrain's geoms."""
    from flipwalker.sim.terrain import terrain_xml

    include = "" if robot_file is None else f'<include file="{robot_file}"/>'

    return f"""<mujoco model="flipwalker_{design.name} on {terrain}">
  {include}
  <statistic center="0 0 0.05" extent="0.6"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-25" offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="512"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.55 0.5" rgb2="0.45 0.45 0.42"
             width="300" height="300" mark="edge" markrgb="0.3 0.3 0.3"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    {terrain_xml(terrain, seed)}
  </worldbody>
</mujoco>
"""


def compile_model(design: Design, terrain: str = "floor", seed: int = 0, profile: dict | None = None):
    """The scene compiled into a mujoco.MjModel (robot file passed as an in-memory asset; `profile` as
    robot_xml's)."""
    import mujoco

    scene = scene_xml(design, terrain, seed=seed)  # an unknown terrain fails here with the known ones
    assets = {"flipwalker.xml": robot_xml(design, profile).encode()}
    return mujoco.MjModel.from_xml_string(scene, assets)
