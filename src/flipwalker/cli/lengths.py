"""Lengths typed at the CLI's edge in millimetres (and masses in grams): each option's range, and the smallest
value it plausibly takes.

Below that smallest value the user most likely typed metres (or kilograms): `run step --height 0.08` would
otherwise build a 0.08 mm step (a geom MuJoCo rejects) and `run gap --width 0.18` a gap nobody meant, so it
gets one line with the value they probably meant instead.
"""

from __future__ import annotations

from flipwalker import units
from flipwalker.cli.errors import fail

# option -> (smallest plausible value, edge unit): a tenth or less of the presets' values or of any obstacle
# the twin resolves, and above what metres (kilograms) typed by mistake give. Zero stays allowed where the
# option allows it (a drop of 0 is the floor, an approach of 0 is at the face).
SMALLEST = {
    # obstacles and runs
    "height": (5.0, "mm"), "drop": (1.0, "mm"), "width": (10.0, "mm"), "approach": (1.0, "mm"),
    "placement": (1.0, "mm"), "snow_depth": (1.0, "mm"), "distance": (10.0, "mm"),
    "scan": (0.5, "mm"), "resolution": (0.1, "mm"),  # a search's grid and its bisection
    # the design (cli/designs.FIELDS); Table 1's Model S and L lie 6-70x above each
    "segment": (20.0, "mm"),
    "stacked_height": (10.0, "mm"),
    "mass": (10.0, "g"),  # the design's own floor (params.MIN_MASS)
    "inner_radius": (1.0, "mm"), "outer_radius": (2.0, "mm"),
    "leg": (10.0, "mm"), "offset": (1.0, "mm"),
    "tip_radius": (0.5, "mm"), "wheel_radius": (3.0, "mm"), "wheel_track": (10.0, "mm"),
}


def plausible(option: str, value) -> None:
    """One red line (exit 2) where `value` (None: left out) lies above 0 but below the smallest plausible
    value of `option`, with the value a thousand times larger where that one is plausible."""
    smallest, unit = SMALLEST[option]
    if value is None or not 0 < value < smallest:
        return
    flag = f"--{option.replace('_', '-')} {value:g} {unit}: too small"
    guess = units.mm(value)  # the value read as metres, in mm (kilograms in g: the same 1e3)
    fail(f"{flag}; did you mean {guess:g} {unit}?" if guess >= smallest else f"{flag}: at least {smallest:g} {unit}")


def check_mm(option: str, value, high_m: float, zero_allowed: bool) -> None:
    """A length option typed in mm (None: left out) within 0 (or above) up to high_m metres and plausible, or
    one red line."""
    if value is None:
        return
    if not (value >= 0 if zero_allowed else value > 0) or value > units.mm(high_m):  # NaN fails too
        fail(f"--{option.replace('_', '-')} {value:g} mm: allowed {'0 to' if zero_allowed else 'above 0 up to'} "
             f"{units.mm(high_m):g} mm")
    plausible(option, value)
