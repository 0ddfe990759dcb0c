"""Cost of transport, eq. (17), and what the paper's measurements predict for our twin (Table 2: paper.py).

The paper measured Model L over 10 body lengths on a flat epoxy floor, flipping and driving, and its
idle draw (flipwalker.paper). E = CoT m g d turns those into energies; the Table 1 speeds turn them into
run times and mean powers. These are predictions to compare the twin's power model against, not fit targets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker import paper
from flipwalker.design.flipping import G
from flipwalker.design.params import MODEL_L, Design, DesignError

PAPER_DISTANCE = paper.COT_DISTANCE.si
"""The CoT trial distance, 10 body lengths of Model L, m."""

PAPER_COT = {mode: printed.si for mode, printed in paper.COT.items()}
"""Model L's measured cost of transport per mode (Section IV-C)."""


def cost_of_transport(energy: float, mass: float, distance: float) -> float:
    """Eq. (17): CoT = E / (m g d), dimensionless."""
    for name, value in (("energy", energy), ("mass", mass), ("distance", distance)):
        if not math.isfinite(value) or value < 0 or (value == 0 and name != "energy"):
            raise DesignError(name, value, "a finite number > 0" if name != "energy" else ">= 0 J")
    return energy / (mass * G * distance)


def energy(cot: float, mass: float, distance: float) -> float:
    """Eq. (17) solved for E = CoT m g d, J."""
    return cot * mass * G * distance


@dataclass(frozen=True)
class Prediction:
    """What one mode's measured CoT implies for a run of `distance` m at `speed` m/s (SI)."""

    mode: str
    cot: float
    distance: float
    speed: float
    energy: float
    duration: float
    mean_power: float
    idle_energy: float  # what the idle draw alone costs over that duration, J


def predictions(design: Design = MODEL_L, distance: float = PAPER_DISTANCE) -> list[Prediction]:
    """The flipping and driving predictions at the paper's CoT and the design's Table 1 speeds."""
    if design.trial is None:
        raise DesignError("trial", None, "a preset with the paper's measured speeds (Model S or L)")
    speeds = {"flipping": design.trial.flip_speed_bl_per_s, "driving": design.trial.drive_speed_bl_per_s}
    out = []
    for mode, cot in PAPER_COT.items():
        e = energy(cot, design.mass, distance)
        v = speeds[mode] * design.segment_length
        t = distance / v
        out.append(Prediction(mode, cot, distance, v, e, t, e / t, design.idle_power * t))
    return out
