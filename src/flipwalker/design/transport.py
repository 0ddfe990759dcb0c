"""Cost of transport, eq. (17), Table 2's peers, and what the paper's measurements predict for our twin.

The paper measured Model L over 10 body lengths (2.5 m) on a flat epoxy floor: CoT 16.98 flipping and
3.27 driving, idle draw 2.58 W. E = CoT m g d turns those into energies; the Table 1 speeds turn them into
run times and mean powers. These are predictions to compare the twin's power model against, not fit targets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker.design.flipping import G
from flipwalker.design.params import MODEL_L, Design, DesignError

PAPER_DISTANCE = 2.5
"""The CoT trial distance, 10 body lengths of Model L, m."""

PAPER_COT = {"flipping": 16.98, "driving": 3.27}
"""Model L's measured cost of transport per mode (Section IV-C)."""


@dataclass(frozen=True)
class Peer:
    """One row of Table 2: cost of transport (a range where the paper gives one) and mass."""

    name: str
    cot_low: float
    cot_high: float
    mass: float  # kg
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
