"""A sweep's points: the product of its params' values times its seeds, each with every input it runs on.

A param is a Design field (SI) or an option of the experiment (experiments.registry); one value fixes it,
several sweep it. A point's key is a hash of all its inputs (the whole design, every option, the seed), so
a rerun finds the points it already has however they were spelled, and a changed input is a new point.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass

from flipwalker.design.params import Design, DesignError
from flipwalker.experiments.registry import BROKEN, EXPERIMENTS
from flipwalker.sweeps.catalog import DESIGN_FIELDS

MAX_POINTS = 100_000


@dataclass(frozen=True)
class Point:
    """One run: inputs maps every input column to its value (SI); design is None where reason says why
    the inputs are no valid design."""

    key: str
    experiment: str
    inputs: dict
    design: Design | None
    reason: str | None
    conditions: dict | None = None  # {"spread", "calibration"} the run is under (Sweep.conditions); None: neither


@dataclass(frozen=True)
class Sweep:
    """experiment (a registered name) over params {name: [SI values]} from base, for each seed in seeds; with
    `spread` each seed draws its robot (sim.trials), `profile` the calibration factors its mean robot has."""

    experiment: str
    base: Design
    params: dict
    seeds: tuple
    spread: bool = False
    profile: dict | None = None

    @property
    def conditions(self) -> dict | None:
        """What every point runs under, where it is not the plain datasheet robot: part of each key (a point
        of another profile is another point) and of the folder's manifest, not a row column."""
        if not (self.spread or self.profile):
            return None
        return {"spread": bool(self.spread), "calibration": dict(sorted((self.profile or {}).items())) or None}

    def __post_init__(self):
        if self.experiment not in EXPERIMENTS:
            raise ValueError(f"unknown experiment {self.experiment!r}; known: {', '.join(EXPERIMENTS)}"
                             + "".join(f" ({why})" for why in BROKEN))
        options = EXPERIMENTS[self.experiment].option_of
        for name, values in self.params.items():
            if name not in DESIGN_FIELDS and name not in options:
                raise ValueError(f"unknown param {name!r}: a Design field or an option of {self.experiment} "
                                 f"({', '.join(options)})")
            if not values:
                raise ValueError(f"param {name!r} has no value")
            for v in values if name in options else ():
                why = options[name].check(v)
                if why is not None:
                    raise ValueError(f"param {name} = {v!r}: {why}")
        if not self.seeds or min(self.seeds) < 0:
            raise ValueError("seeds: at least one, none negative")
        if self.size > MAX_POINTS:
            raise ValueError(f"{self.size} points: at most {MAX_POINTS} in one sweep")

    @property
    def size(self) -> int:
        return math.prod(len(v) for v in self.params.values()) * len(self.seeds)

    def column(self, name: str) -> str:
        """The row column a param's values stand in."""
        option = EXPERIMENTS[self.experiment].option_of.get(name)
        return name if option is None else option.column

    def swept(self) -> list[str]:
        """The params with more than one value, in the order given."""
        return [name for name, values in self.params.items() if len(values) > 1]

    def points(self) -> list[Point]:
        """Every point, param-major in the order given, seeds innermost."""
        experiment = EXPERIMENTS[self.experiment]
        names, held = list(self.params), self.conditions
        out = []
        for combo in itertools.product(*self.params.values()):
            given = dict(zip(names, combo))
            changes = {k: v for k, v in given.items() if k in DESIGN_FIELDS
                       and not math.isclose(v, getattr(self.base, k), rel_tol=1e-9)}
            design, reason = self.base, None
            if changes:
                try:
                    design = self.base.with_(name=self.base.name + " " + " ".join(f"{k}={v:g}" for k, v in changes.items()),
                                             trial=None, **changes)
                except DesignError as e:
                    design, reason = None, str(e)
            options = {**experiment.defaults(), **{experiment.option_of[k].column: experiment.option_of[k].kind(v)
                                                  for k, v in given.items() if k in experiment.option_of}}
            fields = {f: changes.get(f, getattr(self.base, f)) for f in DESIGN_FIELDS}
            for seed in self.seeds:
                inputs = {"experiment": self.experiment, "model": self.base.name, **fields, **options, "seed": seed}
                key = key_of(inputs if held is None else {**inputs, "conditions": held})
                out.append(Point(key, self.experiment, {"key": key, **inputs}, design, reason, held))
        return out


def key_of(inputs: dict) -> str:
    """A point's name: a hash of its inputs (floats by their exact repr)."""
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:24]
