"""Every number the paper prints, once: its value as printed, its unit and where it is printed.

Floor 1: the presets (`design.params`), the cost-of-transport model (`design.transport`) and the report
read their paper numbers from here and nowhere else. `Printed.si` gives the SI value the code works in.
Rows are found by name (`table_2("FlipWalker", "flipping")`), never by position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

_PER_SI = {"mm": 1000.0, "g": 1000.0, "kg": 1.0, "m": 1.0, "W": 1.0, "BL/s": 1.0, "s": 1.0, "-": 1.0}  # units in one SI unit


@dataclass(frozen=True)
class Printed:
    """One printed number: `value` in `unit`, from `where` (table, section, figure)."""

    value: float
    unit: str
    where: str

    @property
    def si(self) -> float:
        """The value in SI units (m, kg, rad; BL/s and dimensionless as they are)."""
        if self.unit == "deg":
            return math.radians(self.value)
        return self.value / _PER_SI[self.unit]


def _table_1(length, leg, weight, h_trial, drive_speed):
    t = "Table 1"
    return {"length": Printed(length, "mm", t + ", dimensions (first figure)"),
            "width": Printed(75.0, "mm", t + ", dimensions (second figure)"),
            "height": Printed(100.0, "mm", t + ", dimensions (third figure)"),
            "d": Printed(26.8, "mm", t), "L": Printed(leg, "mm", t), "weight": Printed(weight, "g", t),
            "h_trial": Printed(h_trial, "mm", t), "flip_speed": Printed(0.2, "BL/s", t + ", maximum flipping speed"),
            "drive_speed": Printed(drive_speed, "BL/s", t + ", maximum motor-driving speed")}


TABLE_1 = {"S": _table_1(220.0, 143.5, 708.43, 42.5, 1.10), "L": _table_1(250.0, 173.5, 777.78, 78.0, 0.95)}
"""Table 1, per model: dimensions, d, L, weight, h_trial and the two speeds."""

INNER_RADIUS = Printed(12.0, "mm", "Section III-A, r_a = r_b")
OUTER_RADIUS = Printed(20.0, "mm", "Section III-A, R_a = R_b")
SERVO_ROM = Printed(270.0, "deg", "Section III-A, the servo's range of motion (theta_max = RoM / 2)")
WHEEL_DISTANCE = Printed(153.5, "mm", "Section IV-A, the distance between the robot's own wheels")
GAP = Printed(180.0, "mm", "Section IV-A, Fig. 5")
GAP_FLIPS_S = Printed(15.0, "s", "Section IV-A, Fig. 5: the bridge's flip starts at t = 4 s, the flip after the "
                      "repositioning ends at t = 19 s")
STAGE = Printed(80.0, "mm", "Section IV-B, Fig. 7")
FRAME = Printed(138.70, "mm", "Section IV-B, Fig. 8")
IDLE_POWER = Printed(2.58, "W", "Section IV-C")
COT_DISTANCE = Printed(2.5, "m", "Section IV-C, 10 body lengths of Model L")
COT = {"flipping": Printed(16.98, "-", "Section IV-C"), "driving": Printed(3.27, "-", "Section IV-C")}
"""Model L's measured cost of transport per mode."""


@dataclass(frozen=True)
class Peer:
    """One row of Table 2: cost of transport (a range where the paper prints one) and mass, kg."""

    name: str
    cot_low: float
    cot_high: float
    mass: float
    note: str = ""


TABLE_2 = (
    Peer("ANYmal", 1.2, 1.2, 30.0),
    Peer("Cheetah-Cub", 6.9, 6.9, 1.1),
    Peer("M4", 2.6, 27.0, 5.6),
    Peer("GOAT", 0.1, 0.1, 1.6, "rolling"),
    Peer("GOAT", 0.8, 0.8, 1.6, "driving"),
    Peer("ART", 10.6, 30.0, 9.0),
    Peer("FlipWalker", 16.98, 16.98, 0.77, "flipping"),
    Peer("FlipWalker", 3.27, 3.27, 0.77, "driving"),
)
"""Table 2 as printed (its FlipWalker 0.77 kg is Table 1's 777.78 g rounded down; the abstract says 0.78)."""


def table_2(name: str, note: str = "") -> Peer:
    """The Table 2 row of robot `name` (and mode `note`); KeyError names the rows there are."""
    for peer in TABLE_2:
        if (peer.name, peer.note) == (name, note):
            return peer
    raise KeyError("no Table 2 row %r %r; rows: %s" % (name, note, ", ".join(
        f"{p.name} {p.note}".strip() for p in TABLE_2)))
