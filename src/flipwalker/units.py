"""The units at the edge, named once: millimetres, grams and degrees outside (the CLI, its reports), SI inside.

Floor 1: pure Python, importing nothing of flipwalker. Each conversion keeps the arithmetic its callers always
did, because `x / 1000.0` and `x * 1e-3` can differ in the last bit and the JSON outputs are compared bit for
bit: an option typed in mm becomes metres by `from_mm` (a division by 1000.0, as `run`'s options always were),
a Design field or an experiment's Option by its factor `MM` (a multiplication: `value * MM`, as
cli/designs.FIELDS and experiments/spec.Option always were); metres are shown in mm by `mm` (`1e3 * x`, which
is `x * 1e3` exactly), radians in degrees by `deg` (`math.degrees`).
"""

from __future__ import annotations

import math

MM = 1e-3
"""m per mm: the factor from a length typed in mm to SI (`value * MM`)."""
G = 1e-3
"""kg per g: the factor from a mass typed in g to SI (`value * G`)."""
DEG = math.pi / 180.0
"""rad per degree: the factor from an angle (or angular speed) typed in degrees to SI (`value * DEG`)."""
MM_PER_M = 1e3
"""mm per m: metres (SI) shown in millimetres (`MM_PER_M * metres`)."""
G_PER_KG = 1e3
"""g per kg: kilograms (SI) shown in grams (`G_PER_KG * kilograms`)."""


def mm(metres):
    """Metres (a float, or a numpy array) in millimetres: `1e3 * metres`."""
    return MM_PER_M * metres


def from_mm(millimetres: float) -> float:
    """A length typed in millimetres, in metres: `millimetres / 1000.0` (not `* MM`: see the module's note)."""
    return millimetres / 1000.0


def deg(radians: float) -> float:
    """Radians in degrees: `math.degrees(radians)`."""
    return math.degrees(radians)
