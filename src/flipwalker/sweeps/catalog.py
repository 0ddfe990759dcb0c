"""What each experiment of a sweep takes and measures: its options (SI, with the unit typed at the edge),
its output columns (typed, so every row of an experiment has one schema) and how one point runs it.

`run_point` is what a worker executes, in a local process or on a Dask worker: one seeded run of one
experiment (flipwalker.experiments) on one design, returned as one row.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields

from flipwalker.design.params import Design
from flipwalker.protocol import DONE

MM = 1e-3
ROW_FIELDS = ("key", "experiment", "model")  # first columns; then the design, the options, the seed, the
# outputs, and the row's bookkeeping (STATUS_FIELDS)
STATUS_FIELDS = (("status", "string"), ("outcome", "string"), ("reason", "string"), ("wall_s", "float64"),
                 ("version", "string"))
STATUSES = ("ok", "invalid", "diverged")  # ran to its outcome; not a valid design (reason); physics diverged
DESIGN_FIELDS = tuple(f.name for f in fields(Design) if f.name not in ("name", "trial"))  # SI columns


@dataclass(frozen=True)
class Option:
    """An experiment option: `--param NAME=...` sets it (NAME as typed), the row carries it as `column`.

    default and bounds are SI (factor: edge unit to SI); kind is float, int or str (str: one of choices)."""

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

    def check(self, value) -> str | None:
        """Why `value` (SI) is not allowed, or None."""
        if self.kind is str:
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


@dataclass(frozen=True)
class Experiment:
    name: str
    function: str  # the flipwalker.experiments function it runs
    options: tuple
    outputs: tuple  # (column, pyarrow type name)
    measure: Measure
    help: str = ""
    option_of: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        self.option_of.update({o.name: o for o in self.options})

    def defaults(self) -> dict:
        return {o.column: o.default for o in self.options}


def _terrains():
    from flipwalker.experiments.terrain import SURFACES as TRIALS
    from flipwalker.experiments.terrain import WAYS
    from flipwalker.sim.terrain import SURFACES, TERRAINS

    return tuple(TERRAINS), tuple(SURFACES), TRIALS, WAYS


TERRAINS, SURFACES, _TRIAL_SURFACES, _WAYS = _terrains()
_RUN = (("distance_m", "float64"), ("advance_per_cycle_m", "float64"), ("speed_m_per_s", "float64"),
        ("speed_bl_per_s", "float64"), ("flips_ok", "int64"), ("flips_failed", "int64"), ("energy_j", "float64"),
        ("idle_energy_j", "float64"), ("cost_of_transport", "float64"), ("sim_seconds", "float64"),
        ("max_joint_error_m", "float64"))
_FLIP_ONLY = ("advance_per_cycle_m", "flips_ok", "flips_failed")
_COT = (("cot", "float64"), ("speed_bl_per_s", "float64"), ("energy_j", "float64"), ("idle_energy_j", "float64"),
        ("motor_energy_j", "float64"), ("distance_m", "float64"), ("sim_seconds", "float64"), ("outcome", "string"))
_TERRAIN = Option("terrain", "terrain", str, "floor", help="the ground", choices=TERRAINS)
_SURFACE = Option("terrain", "terrain", str, "floor", help="the flat ground's surface", choices=SURFACES)
_DISTANCE = Option("distance", "target_distance_m", float, 2.5, "mm", MM, "the distance to cover", low=0.0, high=50.0)
_WALK, _DRIVE = (Measure("speed_bl_per_s", f"{what} speed", "BL/s") for what in ("flip-walking", "driving"))
_HEIGHT = dict(unit="mm", factor=1e3)

EXPERIMENTS = {e.name: e for e in (
    Experiment("walk", "run_flip", (
        Option("cycles", "cycles", int, 2, help="4-step flip-walking cycles", low=0, high=100),
        _TERRAIN,
        Option("distance", "target_distance_m", float, None, "mm", MM,
               "walk until this distance instead of the cycles", low=0.0, high=50.0)),
        _RUN, _WALK, "flip-walk the ground (flipwalker run flat)"),
    Experiment("drive", "run_drive", (
        _DISTANCE, _TERRAIN, Option("duty", "duty", float, 1.0, help="wheel duty", low=0.0, high=1.0)),
        tuple(o for o in _RUN if o[0] not in _FLIP_ONLY), _DRIVE, "drive straight on the wheels (run flat --mode drive)"),
    Experiment("cot", "cost_of_transport", (_DISTANCE,),
               tuple((f"{mode}_{c}", t) for mode in ("flip", "drive") for c, t in _COT),
               Measure("flip_cot", "cost of transport, flipping", ""), "cost of transport flipping and driving"),
    Experiment("climb", "measured_climbing_height", (
        _SURFACE,
        Option("scan", "scan_m", float, 0.01, "mm", MM, "ledge steps of the search", low=0.0, high=0.2),
        Option("resolution", "resolution_m", float, 0.002, "mm", MM, "bisection of the search", low=0.0, high=0.2)),
        (("climb_height_m", "float64"), ("failed_height_m", "float64"), ("failure", "string"), ("runs", "int64"),
         ("model_h_m", "float64")),
        Measure("climb_height_m", "climbing height h", prediction="model_h_m", predicted_by="eq. (3)", **_HEIGHT),
        "the highest ledge the climbing flip gets up (run climb), beside eq. (3)"),
    Experiment("step", "highest_step", (
        _SURFACE,
        Option("approach", "approach_m", float, None, "mm", MM, "start this far short of the face (default: "
               "the best of 0, 40, 80, 120)", low=0.0, high=0.5, closed=True),
        Option("scan", "scan_m", float, 0.01, "mm", MM, "step heights of the search", low=0.0, high=0.2),
        Option("resolution", "resolution_m", float, 0.002, "mm", MM, "bisection of the search", low=0.0, high=0.2)),
        (("height_m", "float64"), ("best_approach_m", "float64"), ("failed_height_m", "float64"),
         ("failure", "string"), ("runs", "int64")),
        Measure("height_m", "highest step", **_HEIGHT), "the highest step flip-walked onto (run step)"),
    Experiment("gap", "run_gap", (
        Option("width", "width_m", float, 0.18, "mm", MM, "the gap's width", low=0.0, high=0.5),
        Option("placement", "placement_m", float, 0.02, "mm", MM, "start this far short of the near edge",
               low=0.0, high=0.2, closed=True)),
        (("crossed", "float64"), ("flips_ok", "int64"), ("flips_failed", "int64"), ("sim_seconds", "float64")),
        Measure("crossed", "share of seeds across", ""), "cross a gap by the cross_gap maneuver (run gap)"),
    Experiment("terrain", "run_terrain", (
        Option("surface", "surface", str, "grass", help="the trial's surface", choices=_TRIAL_SURFACES),
        Option("mode", "mode", str, "flip", help="how it moves", choices=_WAYS),
        Option("distance", "line_m", float, 2.0, "mm", MM, "the line ahead of the rear end", low=0.0, high=2.5)),
        (("success", "float64"), ("time_to_line_s", "float64"), ("advance_m", "float64"),
         ("speed_bl_per_s", "float64"), ("energy_j", "float64"), ("cost_of_transport", "float64"),
         ("flips_ok", "int64"), ("flips_failed", "int64"), ("sim_seconds", "float64")),
        Measure("speed_bl_per_s", "mean speed to the line", "BL/s"),
        "to a line on a trial surface, flipping, driving or travelling (run terrain)"),
)}


def _walk(design, o, seed):
    from flipwalker.experiments import run_flip

    r = run_flip(design, cycles=o["cycles"], seed=seed, terrain=o["terrain"], distance=o["target_distance_m"])
    return r.as_dict(), r.outcome


def _drive(design, o, seed):
    from flipwalker.experiments import run_drive

    r = run_drive(design, distance=o["target_distance_m"], seed=seed, terrain=o["terrain"], duty=o["duty"])
    return r.as_dict(), r.outcome


def _cot(design, o, seed):
    from flipwalker.experiments import cost_of_transport

    found = cost_of_transport(design, seed=seed, distance=o["target_distance_m"])
    out = {f"{mode}_{k}": v for mode, r in found.items()
           for k, v in {**r, "cot": r["twin_cot"]}.items()}
    failed = [f"{mode}: {r['outcome']}" for mode, r in found.items() if r["outcome"] != DONE]
    return out, "; ".join(failed) or DONE


def _climb(design, o, seed):
    from flipwalker.design.climbing import climbing_height
    from flipwalker.experiments import measured_climbing_height

    found = measured_climbing_height(design, seed, o["scan_m"], o["resolution_m"], ground=o["terrain"])
    out = {**found, "runs": len(found["runs"]), "model_h_m": climbing_height(design)}
    return out, _search_outcome(found, "climb_height_m")


def _step(design, o, seed):
    from flipwalker.experiments import APPROACHES, highest_step

    approaches = APPROACHES if o["approach_m"] is None else (o["approach_m"],)
    found = highest_step(design, seed, approaches, o["scan_m"], o["resolution_m"], ground=o["terrain"])
    out = {**found, "runs": len(found["runs"]), "best_approach_m": found["approach_m"]}
    return out, _search_outcome(found, "height_m")


def _gap(design, o, seed):
    from flipwalker.experiments import run_gap

    r = run_gap(design, o["width_m"], seed, placement=o["placement_m"])
    return {**r.as_dict(), "crossed": float(r.crossed)}, r.outcome


def _terrain(design, o, seed):
    from flipwalker.experiments import run_terrain

    r = run_terrain(design, o["surface"], o["mode"], seed, distance=o["line_m"])
    return {**r.as_dict(), "success": float(r.success)}, r.outcome


def _search_outcome(found: dict, height: str) -> str:
    """A search for the highest: done where it found a height, else why the lowest try failed."""
    return DONE if found[height] is not None else (found["failure"] or "failed: climbed nothing")


RUNNERS = {"walk": _walk, "drive": _drive, "cot": _cot, "climb": _climb, "step": _step, "gap": _gap, "terrain": _terrain}


def version() -> str:
    from flipwalker import __version__

    return __version__


def row(point, outputs: dict | None, status: str, outcome=None, reason=None, wall_s=0.0) -> dict:
    """One Parquet row: the point's inputs, the experiment's outputs (None where it did not run), bookkeeping."""
    experiment = EXPERIMENTS[point.experiment]
    out = dict(point.inputs)
    out.update({c: None if outputs is None else outputs.get(c) for c, _ in experiment.outputs})
    out.update(status=status, outcome=outcome, reason=reason, wall_s=wall_s, version=version())
    return out


def run_point(point) -> dict:
    """Run one point (a worker's job): its experiment, seeded, on its design; a diverged twin is a row too."""
    from flipwalker import experiments  # noqa: F401 -- imported (MuJoCo too) before the clock starts
    from flipwalker.sim import SimulationError

    if point.reason is not None:
        return row(point, None, "invalid", reason=point.reason)
    options = {o.column: point.inputs[o.column] for o in EXPERIMENTS[point.experiment].options}
    t0 = time.perf_counter()
    try:
        outputs, outcome = RUNNERS[point.experiment](point.design, options, point.inputs["seed"])
    except SimulationError as e:
        return row(point, None, "diverged", reason=str(e), wall_s=time.perf_counter() - t0)
    return row(point, outputs, "ok", outcome=outcome, wall_s=time.perf_counter() - t0)


def run_points(points) -> list:
    """Run several points, one after the other (a Dask task): their rows. The worker's thread keeps a Twin
    between points of one design (seeds run innermost), across its tasks too."""
    from flipwalker.experiments.harness import keep_twins

    keep_twins()
    return [run_point(p) for p in points]
