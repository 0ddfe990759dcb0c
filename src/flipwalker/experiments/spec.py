"""The shape every experiment declares (experiments.registry holds one declaration each): its options (SI,
with the unit typed at the edge), its output columns (typed, so every row of an experiment has one schema),
what it measures, and `run(design, options, seed) -> Result`. `flipwalker run NAME`, `flipwalker sweep
NAME` and the report read nothing else about an experiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from flipwalker.units import MM as MM  # an Option's factor from mm (experiments.registry's)
NAME = "abcdefghijklmnopqrstuvwxyz_"  # an experiment's or option's name: lower case and underscores


class Refused(ValueError):
    """An input an experiment cannot run on (a recording that is not one, say), in one sentence: `run` prints
    it and exits 2, a sweep's row carries it."""


@dataclass(frozen=True)
class Option:
    """An experiment option: `--NAME` (run) or `--param NAME=...` (sweep) sets it, in `unit`; the row
    carries it as `column`, SI.

    default and bounds are SI (factor: edge unit to SI); kind is float, int or str (str: one of choices, or
    any text where there are none: a file's path)."""

    name: str
    column: str
    kind: type
    default: object
    unit: str = ""
    factor: float = 1.0
    help: str = ""
    choices: tuple = ()
    low: float | None = None  # lower bound, SI: exclusive (or inclusive where closed)
    high: float | None = None  # inclusive upper bound, SI
    closed: bool = False
    valid: object = None  # a str option's own check, where choices cannot list its values: value -> why not, or None

    def check(self, value) -> str | None:
        """Why `value` (SI) is not allowed, or None."""
        if self.kind is str:
            if self.valid is not None:
                return self.valid(value)
            if not self.choices:
                return None if isinstance(value, str) and value else "a text (a file's path)"
            return None if value in self.choices else f"allowed: {', '.join(self.choices)}"
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            return "a finite number"
        if self.kind is int and value != int(value):
            return "a whole number"
        below = self.low is not None and (value < self.low if self.closed else value <= self.low)
        if below or (self.high is not None and value > self.high):
            lo = "" if self.low is None else f"{self.low / self.factor:g} {'<=' if self.closed else '<'} "
            hi = "" if self.high is None else f" <= {self.high / self.factor:g}"
            return f"allowed: {lo}{self.name}{hi}" + (f" {self.unit}" if self.unit else "")
        return None


@dataclass(frozen=True)
class Axis:
    """A quantity a summary or a figure shows: its row column, its label, its edge unit, SI to edge factor."""

    column: str
    label: str
    unit: str
    factor: float = 1.0


@dataclass(frozen=True)
class Measure(Axis):
    """A measured quantity, with the design model's prediction of it where there is one."""

    prediction: str | None = None  # the column of the design model's prediction of it, if there is one
    predicted_by: str = "design model"  # what makes that prediction
    also: tuple = ()  # Axis of each further output a person's line shows after it


@dataclass(frozen=True)
class PaperFigure:
    """What the report sets an experiment's measure beside: the paper's value of it (a flipwalker.paper
    Printed, in the measure's edge unit) for each preset, and the report's section for the row."""

    section: str
    values: dict  # {"L": Printed, "S": Printed}: the presets it is printed for


@dataclass(frozen=True)
class Result:
    """One run of an experiment: its outputs by column (SI) and its outcome ("done" or why not)."""

    measure: Measure
    outputs: dict
    outcome: str

    def as_row(self) -> dict:
        """The outputs and the outcome, as one flat row."""
        return {**self.outputs, "outcome": self.outcome}

    def value(self):
        """The measure, SI (None where the run gave none)."""
        return self.outputs.get(self.measure.column)

    def line(self) -> str:
        """One line for a person: the measure in its edge unit (and the further outputs it names), and the
        outcome."""
        m = self.measure
        shown = [_shown(self.value(), m)] + [f"{a.label} {_shown(self.outputs.get(a.column), a)}" for a in m.also]
        return f"{m.label}: {', '.join(shown)} ({self.outcome})"


def _shown(value, axis: Axis) -> str:
    """`value` (SI) in `axis`'s edge unit, for a person."""
    return "none" if value is None else f"{value * axis.factor:.4g}" + (f" {axis.unit}" if axis.unit else "")


@dataclass(frozen=True)
class Experiment:
    """One experiment: `run(design, options, seed) -> Result`, options by column in SI."""

    name: str
    options: tuple
    outputs: tuple  # (column, pyarrow type name)
    measure: Measure
    run: object  # callable(design, options, seed) -> Result
    help: str = ""
    paper: PaperFigure | None = None  # set: the report runs it on the presets, beside the paper's value
    option_of: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        self.option_of.update({o.name: o for o in self.options})

    def defaults(self) -> dict:
        return {o.column: o.default for o in self.options}

    def result(self, outputs: dict, outcome: str) -> Result:
        """A Result of this experiment's measure."""
        return Result(self.measure, outputs, outcome)

    def problems(self) -> list:
        """What makes this declaration unusable (names, clashes), as sentences; [] when it is sound."""
        found = [f"name {n!r}: use lower case letters and underscores" for n in
                 [self.name] + [o.name for o in self.options] if not n or set(n) - set(NAME)]
        names = [o.name for o in self.options]
        found += [f"option {n!r} declared twice" for n in sorted(set(names)) if names.count(n) > 1]
        columns = [c for c, _ in self.outputs]
        if self.measure.column not in columns:
            found.append(f"its measure {self.measure.column!r} is not one of its outputs")
        found += [f"option {o.name!r}: default {o.default!r}: {o.check(o.default)}" for o in self.options
                  if o.default is not None and o.check(o.default)]
        if self.paper is not None:
            found += [f"the paper's {key} figure is in {p.unit}, its measure in {self.measure.unit or 'no unit'}"
                      for key, p in self.paper.values.items() if p.unit != (self.measure.unit or "-")]
        return found
