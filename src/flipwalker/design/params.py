"""The robot's design parameters in SI units, the two prototypes of Table 1, and their validation.

Every length is in metres, every angle in radians, masses in kilograms, torques in N m. Millimetres and
degrees appear only at the user's edge (the CLI, the panel and reports).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from flipwalker import paper


class DesignError(ValueError):
    """A design parameter is out of its physical range. The message names the field, value and range;
    `involves` names the other fields a check that ties several together also read (any may be to blame)."""

    def __init__(self, name: str, value: object, allowed: str, involves: tuple = ()):
        self.field, self.value, self.allowed, self.involves = name, value, allowed, tuple(involves)
        super().__init__(f"invalid design: {name} = {value!r}; allowed: {allowed}")


@dataclass(frozen=True)
class Trial:
    """What the paper measured on a prototype (Table 1); kept apart from what defines the design."""

    flip_speed_bl_per_s: float  # maximum flipping speed, body lengths per second
    drive_speed_bl_per_s: float  # maximum motor-driving speed, body lengths per second
    h_trial: float  # measured climbing height, m


_L = paper.TABLE_1["L"]


@dataclass(frozen=True)
class Design:
    """A FlipWalker design: two equal segments joined by a Jacob's-ladder cable joint.

    Symbols follow the paper (Section III, Fig. 3(a)). Table 1's length is one segment's (its legs fold
    inside it; docs/paper-errata.md E8), and one segment is the body length (BL) of every speed.
    """

    name: str = "custom"  # the defaults are Model L's (Table 1) where the paper prints a value
    segment_length: float = _L["length"].si  # one segment, end to end = 1 BL (Table 1's length; E8), m
    width: float = _L["width"].si  # robot width, m
    height: float = _L["height"].si  # robot height, two segments stacked (E8), m
    mass: float = _L["weight"].si  # total mass of both segments, kg
    r: float = paper.INNER_RADIUS.si  # r_a = r_b, internal radius of the rounded segment end, m
    R: float = paper.OUTER_RADIUS.si  # R_a = R_b, external radius of the rounded segment end, m
    leg_length: float = _L["L"].si  # L, leg length from servo axis C to leg tip, m
    servo_offset: float = _L["d"].si  # d, distance from interface centre A to servo axis C, m
    servo_rom: float = paper.SERVO_ROM.si  # servo range of motion; theta_max = rom / 2
    servo_stall_torque: float = 2.06  # tau_m, DS3225 stall torque, N m (21 kg cm, datasheet at 4.8-5 V)
    servo_no_load_speed: float = math.radians(60.0) / 0.15  # DS3225 no-load speed at 5 V, rad/s
    leg_tip_radius: float = 0.006  # rounded leg tip (the paper names it, gives no value; our choice), m
    wheel_radius: float = 0.030  # TT-motor wheel, 60 mm: clears the floor with a upside down on b (E8), m
    wheel_track: float = paper.WHEEL_DISTANCE.si  # across segment a (Section IV-A; errata E8), m
    battery_capacity: float = 3.0 * 3600.0  # one 18650 cell, 3000 mA h, in coulombs
    idle_power: float = paper.IDLE_POWER.si  # ESP32 + camera + boost converter, measured by the paper, W
    wheel_encoders: bool = False  # the TT gearmotors as built have none: wheel speed is then the duty's estimate
    plate: bool = False  # the snow trial's flexible contact plate under each segment (Section IV-B; with_plate)
    trial: Trial | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def segment_thickness(self) -> float:
        """t = r + R: a segment's slab, as thick as its rounded ends, so two stacked put their interface
        centres the paper's |AB| = 32 mm apart (docs/paper-errata.md E8), m."""
        return self.r + self.R

    @property
    def segment_mass(self) -> float:
        """Mass of one segment, m in the paper's dynamics, kg."""
        return self.mass / 2.0

    @property
    def theta_max(self) -> float:
        """theta_max = RoM / 2, the leg's largest angle either side of its neutral, rad."""
        return self.servo_rom / 2.0

    @property
    def interface_distance(self) -> float:
        """|AB| = r + R, the distance between the two interface centres (32 mm in the paper), m."""
        return self.r + self.R

    def with_(self, **changes: object) -> "Design":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


PLATE_MASS = 0.015  # kg, one contact plate: a 1 mm polypropylene sheet (0.9 g/cm^3) over Model L's flat between
# the rounded ends, 218 x 75 mm: 15 g, cut-outs for legs and wheels offset by the magnets; our estimate (no figure printed)


def with_plate(design: "Design") -> "Design":
    """`design` fitted with the snow trial's "easy-change magnetic flexible plate, which increased the effective
    ground contact area to nearly the size of the robot itself" (Section IV-B): one under each segment, its
    mass added to the robot's."""
    return design if design.plate else design.with_(plate=True, mass=design.mass + 2 * PLATE_MASS)


MIN_MASS, MAX_MASS = 0.01, 1000.0  # kg: two segments carrying their servos (one DS3225 alone is 60 g)
_POSITIVE_LENGTHS = ("segment_length", "width", "height", "r", "R", "leg_length", "servo_offset",
                     "leg_tip_radius", "wheel_radius", "wheel_track")
_POSITIVE_OTHERS = ("mass", "servo_stall_torque", "servo_no_load_speed", "battery_capacity")


def _validate(d: Design) -> None:
    """Raise DesignError for the first parameter that is not finite or out of its range."""
    for f in fields(d):
        value = getattr(d, f.name)
        if isinstance(value, float) and not math.isfinite(value):
            raise DesignError(f.name, value, "a finite number")
    for name in ("wheel_encoders", "plate"):
        if not isinstance(getattr(d, name), bool):
            raise DesignError(name, getattr(d, name), "True or False")
    for name in _POSITIVE_LENGTHS + _POSITIVE_OTHERS:
        value = getattr(d, name)
        if not isinstance(value, (int, float)) or isinstance(value, bool) or value <= 0:
            raise DesignError(name, value, "a number > 0")
    if d.segment_length > 10.0:
        raise DesignError("segment_length", d.segment_length, "0 < segment_length <= 10 m")
    if not MIN_MASS <= d.mass <= MAX_MASS:  # below, the flip ODE turns stiff beyond any use; above, no robot of this kind
        raise DesignError("mass", d.mass, "%g kg <= mass <= %g kg" % (MIN_MASS, MAX_MASS))
    if not 0 < d.servo_rom <= 2 * math.pi:
        raise DesignError("servo_rom", d.servo_rom, "0 < servo_rom <= 2 pi rad (360 degrees)")
    if d.idle_power < 0:
        raise DesignError("idle_power", d.idle_power, "a number >= 0")
    if d.leg_length <= d.servo_offset:
        raise DesignError("leg_length", d.leg_length,
                          f"L longer than the servo offset d (its mount); here L = {d.leg_length!r} m, "
                          f"d = {d.servo_offset!r} m",
                          ("servo_offset",))
    if d.r >= d.R:
        raise DesignError("r", d.r, f"0 < r < R = {d.R!r} m (internal radius below external)", ("R",))
    if d.servo_offset + d.leg_length + d.R > d.segment_length:
        raise DesignError("leg_length", d.leg_length,
                          f"d + L + R within the segment length (legs fold inside their segment); here d + L + R "
                          f"= {d.servo_offset + d.leg_length + d.R!r} m, segment length {d.segment_length!r} m",
                          ("servo_offset", "segment_length", "R"))


def _preset(key: str, leg_tip_radius: float) -> Design:
    """Model S or L of Table 1 (paper.TABLE_1); the leg-tip radius is ours (the paper says only that S's
    was smaller)."""
    t = paper.TABLE_1[key]
    return Design(
        name=key, segment_length=t["length"].si, width=t["width"].si, height=t["height"].si,
        mass=t["weight"].si, leg_length=t["L"].si, servo_offset=t["d"].si, leg_tip_radius=leg_tip_radius,
        trial=Trial(flip_speed_bl_per_s=t["flip_speed"].si, drive_speed_bl_per_s=t["drive_speed"].si,
                    h_trial=t["h_trial"].si))


MODEL_S = _preset("S", leg_tip_radius=0.003)
"""Model S of Table 1 (shorter legs, the smaller leg-tip radius)."""

MODEL_L = _preset("L", leg_tip_radius=0.006)
"""Model L of Table 1 (longer legs, larger leg-tip radius)."""

PRESETS = {"S": MODEL_S, "L": MODEL_L}
