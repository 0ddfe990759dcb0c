"""Every experiment, declared once (experiments.spec): `flipwalker run NAME`, `flipwalker sweep NAME` and the
report find them here. A new experiment is its module and one `register(Experiment(...))`.

An experiment outside this package joins by its module: name it in FLIPWALKER_EXPERIMENTS (comma-separated
module names, imported after the built-in ones, in every process: a sweep's spawned workers inherit it), or
declare it under the `flipwalker.experiments` entry-point group of an installed package.
"""

from __future__ import annotations

import importlib
import os

from flipwalker.experiments.column import MAX_ROBOTS, SPACING
from flipwalker.experiments.cot import MODES as COT_MODES
from flipwalker.experiments.gap import PLACEMENT
from flipwalker.experiments.spec import MM, Axis, Experiment, Measure, Option, Refused
from flipwalker.protocol import DONE, GOTO_WAYS

EXPERIMENTS: dict = {}
PLUGINS = "FLIPWALKER_EXPERIMENTS"


def register(experiment: Experiment) -> Experiment:
    """Add `experiment` under its name; a ValueError says what is wrong with a declaration that cannot be."""
    problems = experiment.problems()
    if experiment.name in EXPERIMENTS:
        problems.insert(0, f"an experiment named {experiment.name!r} is registered already")
    if problems:
        raise ValueError(f"experiment {experiment.name!r}: " + "; ".join(problems))
    EXPERIMENTS[experiment.name] = experiment
    return experiment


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
_WALK, _DRIVE, _STACKED = (Measure("speed_bl_per_s", f"{what} speed", "BL/s") for what in (
    "flip-walking", "driving", "stacked driving"))
_HEIGHT = dict(unit="mm", factor=1e3)


def _walk(design, o, seed):
    from flipwalker.experiments import run_flip

    r = run_flip(design, cycles=o["cycles"], seed=seed, terrain=o["terrain"], distance=o["target_distance_m"])
    return WALK.result(r.as_dict(), r.outcome)


def _drive(design, o, seed, stacked=False):
    from flipwalker.experiments import run_drive

    r = run_drive(design, distance=o["target_distance_m"], seed=seed, terrain=o["terrain"], duty=o["duty"],
                  stacked=stacked)
    return (DRIVE_STACKED if stacked else DRIVE).result(r.as_dict(), r.outcome)


def _drive_stacked(design, o, seed):
    return _drive(design, o, seed, stacked=True)


def _cot(design, o, seed):
    from flipwalker.experiments import cost_of_transport

    found = cost_of_transport(design, seed=seed, distance=o["target_distance_m"])
    out = {f"{mode}_{k}": v for mode, r in found.items()
           for k, v in {**r, "cot": r["twin_cot"]}.items()}
    failed = [f"{mode}: {r['outcome']}" for mode, r in found.items() if r["outcome"] != DONE]
    return COT.result(out, "; ".join(failed) or DONE)


def _climb(design, o, seed):
    from flipwalker.design.climbing import climbing_height
    from flipwalker.experiments import measured_climbing_height

    found = measured_climbing_height(design, seed, o["scan_m"], o["resolution_m"], ground=o["terrain"])
    out = {**found, "runs": len(found["runs"]), "model_h_m": climbing_height(design)}
    return CLIMB.result(out, _search_outcome(found, "climb_height_m"))


def _step(design, o, seed):
    from flipwalker.experiments import APPROACHES, highest_step

    approaches = APPROACHES if o["approach_m"] is None else (o["approach_m"],)
    found = highest_step(design, seed, approaches, o["scan_m"], o["resolution_m"], ground=o["terrain"])
    out = {**found, "runs": len(found["runs"]), "best_approach_m": found["approach_m"]}
    return STEP.result(out, _search_outcome(found, "height_m"))


def _gap(design, o, seed):
    from flipwalker.experiments import run_gap

    r = run_gap(design, o["width_m"], seed, placement=o["placement_m"])
    return GAP.result({**r.as_dict(), "crossed": float(r.crossed)}, r.outcome)


def _terrain(design, o, seed):
    from flipwalker.experiments import run_terrain

    r = run_terrain(design, o["surface"], o["mode"], seed, distance=o["line_m"])
    return TERRAIN.result({**r.as_dict(), "success": float(r.success)}, r.outcome)


def _factor_options() -> tuple:
    """An option for each calibration factor and mechanism parameter (sim.profile.FACTORS, MECHANISMS): None
    leaves the run's own."""
    from flipwalker.sim.profile import FACTORS, MECHANISMS

    return tuple(Option(f.name, f.name, float, None, help=f"x the datasheet twin's ({f.low:g}-{f.high:g}; "
                        "default: the run's --calibration, else 1)", low=f.low, high=f.high, closed=True)
                 for f in FACTORS) + tuple(
        Option(m.name, m.name, float, None, help=f"switches the mechanism on, SI ({m.low:g}-{m.high:g}; "
               "default: the run's --calibration's, else off)", low=m.low, high=m.high, closed=True)
        for m in MECHANISMS)


def _profile(o) -> dict:
    """The profile the factor and mechanism options give over the run's own (its --calibration, else the
    datasheet's: every factor 1, no mechanism)."""
    from flipwalker.experiments.harness import conditions
    from flipwalker.sim.profile import DATASHEET, FACTORS, MECHANISMS

    base = conditions().profile or DATASHEET
    out = {f.name: base[f.name] if o[f.name] is None else o[f.name] for f in FACTORS}
    for m in MECHANISMS:
        value = base.get(m.name) if o[m.name] is None else o[m.name]
        if value is not None:
            out[m.name] = value
    return out


def _targets(design, o, seed):
    """The paper's targets on the profile the options give; a factor or spread left None is the run's own
    (`run --calibration F --nominal paper_targets` measures F's mean robot)."""
    from flipwalker.experiments.harness import Conditions, conditions, under
    from flipwalker.experiments.targets import FIT, ROLES, TARGETS, loss, measure

    now = conditions()
    spread = now.spread if o["spread"] is None else bool(o["spread"])
    with under(Conditions(spread, now.operator_s, _profile(o))):
        found = measure(seed, o["role"])
    unmeasured = [t.label for t in TARGETS if t.name in found and found[t.name] is None]
    fit = FIT if o["role"] in ROLES else tuple(found)  # a declared set is what its fit steers by
    return TARGETS_RUN.result({**{t.name: found.get(t.name) for t in TARGETS}, "loss": loss(found, fit=fit)},
                              "failed: " + "; ".join(unmeasured) if unmeasured else DONE)


def _drive_level(design, o, seed):
    from flipwalker.experiments.drive import drive_level

    share, speed, outcome = drive_level(design, o["target_distance_m"], seed, o["terrain"])
    return DRIVE_LEVEL.result({"drive_level": share, "drive_speed_m_s": speed}, outcome)


def _goto(design, o, seed):
    from flipwalker.experiments.goto import run_goto

    r = run_goto(design, o["goal_x_m"], o["goal_y_m"], seed, terrain=o["terrain"], way=o["way"])
    return GOTO.result(r.as_dict(), r.outcome)


def _column(design, o, seed):
    from flipwalker.experiments.column import run_column

    r = run_column(design, o["robots"], o["spacing_m"], seed, terrain=o["terrain"], end=o["end_m"])
    return COLUMN.result(r.as_dict(), r.outcome)


def _search_outcome(found: dict, height: str) -> str:
    """A search for the highest: done where it found a height, else why the lowest try failed."""
    return DONE if found[height] is not None else (found["failure"] or "failed: climbed nothing")


WALK = register(Experiment("walk", (
    Option("cycles", "cycles", int, 2, help="4-step flip-walking cycles", low=0, high=100),
    _TERRAIN,
    Option("distance", "target_distance_m", float, None, "mm", MM,
           "walk until this distance instead of the cycles", low=0.0, high=50.0)),
    _RUN, _WALK, _walk, "flip-walk the ground (flipwalker run flat)"))
_DRIVING = (_DISTANCE, _TERRAIN, Option("duty", "duty", float, 1.0, help="wheel duty", low=0.0, high=1.0))
DRIVE = register(Experiment("drive", _DRIVING, tuple(o for o in _RUN if o[0] not in _FLIP_ONLY), _DRIVE, _drive,
                            "drive straight on the wheels (run flat --mode drive)"))
DRIVE_STACKED = register(Experiment(  # a mode of its own, not an option of drive: its rows and its measure
    # stay apart from the paper's drive in a sweep and in the report; measured after the flip onto the stack
    "drive_stacked", _DRIVING, DRIVE.outputs, _STACKED, _drive_stacked,
    "stack (b onto the wheeled segment a), then drive straight: not a mode of the paper (docs/stacked-driving.md)"))
DRIVE_LEVEL = register(Experiment(
    "drive_level", (Option("distance", "target_distance_m", float, 1.0, "mm", MM, "the distance to drive", low=0.0,
                           high=50.0), _TERRAIN), (("drive_level", "float64"), ("drive_speed_m_s", "float64")),
    Measure("drive_level", "a drive's running current over its starting peak", "",
            also=(Axis("drive_speed_m_s", "its speed", "m/s"),)), _drive_level,
    "a level drive's current over its starting peak and its speed: the gait's drive_level (gait.wheels.Traction) "
    "and drive_speed (its dead reckoning) settings"))
COT = register(Experiment("cot", (_DISTANCE,), tuple((f"{mode}_{c}", t) for mode in COT_MODES for c, t in _COT),
                          Measure("flip_cot", "cost of transport, flipping", ""), _cot,
                          "cost of transport flipping and driving"))
CLIMB = register(Experiment("climb", (
    _SURFACE,
    Option("scan", "scan_m", float, 0.01, "mm", MM, "ledge steps of the search", low=0.0, high=0.2),
    Option("resolution", "resolution_m", float, 0.002, "mm", MM, "bisection of the search", low=0.0, high=0.2)),
    (("climb_height_m", "float64"), ("failed_height_m", "float64"), ("failure", "string"), ("runs", "int64"),
     ("model_h_m", "float64")),
    Measure("climb_height_m", "climbing height h", prediction="model_h_m", predicted_by="eq. (3)", **_HEIGHT),
    _climb, "the highest ledge the climbing flip gets up (run climb), beside eq. (3)"))
STEP = register(Experiment("step", (
    _SURFACE,
    Option("approach", "approach_m", float, None, "mm", MM, "start this far short of the face (default: "
           "the best of 0, 40, 80, 120)", low=0.0, high=0.5, closed=True),
    Option("scan", "scan_m", float, 0.01, "mm", MM, "step heights of the search", low=0.0, high=0.2),
    Option("resolution", "resolution_m", float, 0.002, "mm", MM, "bisection of the search", low=0.0, high=0.2)),
    (("height_m", "float64"), ("best_approach_m", "float64"), ("failed_height_m", "float64"),
     ("failure", "string"), ("runs", "int64")),
    Measure("height_m", "highest step", **_HEIGHT), _step, "the highest step flip-walked onto (run step)"))
GAP = register(Experiment("gap", (
    Option("width", "width_m", float, 0.18, "mm", MM, "the gap's width", low=0.0, high=0.5),
    Option("placement", "placement_m", float, PLACEMENT, "mm", MM, "start this far short of the near edge",
           low=0.0, high=0.2, closed=True)),
    (("crossed", "float64"), ("flips_ok", "int64"), ("flips_failed", "int64"), ("sim_seconds", "float64")),
    Measure("crossed", "share of seeds across", ""), _gap, "cross a gap by the cross_gap maneuver (run gap)"))
TERRAIN = register(Experiment("terrain", (
    Option("surface", "surface", str, "grass", help="the trial's surface", choices=_TRIAL_SURFACES),
    Option("mode", "mode", str, "flip", help="how it moves", choices=_WAYS),
    Option("distance", "line_m", float, 2.0, "mm", MM, "the line ahead of the rear end", low=0.0, high=2.5)),
    (("success", "float64"), ("time_to_line_s", "float64"), ("advance_m", "float64"),
     ("speed_bl_per_s", "float64"), ("energy_j", "float64"), ("cost_of_transport", "float64"),
     ("flips_ok", "int64"), ("flips_failed", "int64"), ("sim_seconds", "float64")),
    Measure("speed_bl_per_s", "mean speed to the line", "BL/s"), _terrain,
    "to a line on a trial surface, flipping, driving or travelling (run terrain)"))

GOTO = register(Experiment("goto", (
    Option("x", "goal_x_m", float, 2.0, "mm", MM, "the goal, ahead of where the robot starts", low=-10.0, high=10.0,
           closed=True),
    Option("y", "goal_y_m", float, 1.0, "mm", MM, "the goal, left of where the robot starts", low=-10.0, high=10.0,
           closed=True),
    _TERRAIN,
    Option("way", "way", str, GOTO_WAYS[0], help="whole flip-walking cycles first, or travel's choice all the way",
           choices=GOTO_WAYS)),
    (("final_error_m", "float64"), ("arrived", "float64"), ("true_x_m", "float64"), ("true_y_m", "float64"),
     ("odometry_x_m", "float64"), ("odometry_y_m", "float64"), ("believed_error_m", "float64"),
     ("odometry_error_m", "float64"), ("time_s", "float64"), ("energy_j", "float64"), ("flips_ok", "int64"),
     ("flips_failed", "int64"), ("phases", "int64")),
    Measure("final_error_m", "distance from the goal at the end (the twin's truth)", **_HEIGHT), _goto,
    "to a point by the robot's own odometry, turning on the stack (gait/goto.py): the truth's final error"))

COLUMN = register(Experiment("column", (
    Option("robots", "robots", int, 3, help="robots in the column, one world", low=2, high=MAX_ROBOTS, closed=True),
    Option("spacing", "spacing_m", float, SPACING, "mm", MM, "the gap each follower keeps behind the robot ahead",
           low=0.0, high=1.0),
    Option("terrain", "terrain", str, "course", help="the ground", choices=TERRAINS),
    Option("end", "end_m", float, None, "mm", MM, "the line every rear end must cross (default: the course's end, "
           "else 2000 ahead of the leader)", low=0.0, high=20.0)),
    (("reached", "int64"), ("closest_approach_m", "float64"), ("touching_ticks", "int64"), ("time_s", "float64"),
     ("sim_seconds", "float64"), ("flips_ok", "int64"), ("flips_failed", "int64")),
    Measure("reached", "robots past the end", ""), _column,
    "a column of robots over the course, each keeping the spacing behind the one ahead by the poses they radio "
    "(gait/column.py): who reached the end, the truth's closest approach"))


def _target_experiment():
    from flipwalker.experiments.targets import TARGETS, role_error

    return Experiment("paper_targets", _factor_options() + (
        Option("role", "role", str, "fit", help="which targets: the fit's, the held-out ones, all, or names joined "
               "by '+' (a fit's declared set: calibrate --fit)", valid=role_error),
        Option("spread", "spread", int, None, help="1: the seed draws the robot around the profile (sim.trials), "
               "0: the mean robot (default: the run's --spread/--nominal)", low=0, high=1, closed=True)),
        tuple((t.name, "float64") for t in TARGETS) + (("loss", "float64"),),
        Measure("loss", "calibration loss (fit targets, squared residuals in tolerances)", ""), _targets,
        "the paper's measurements on the robot a calibration profile describes (flipwalker calibrate)")


TARGETS_RUN = register(_target_experiment())


def _replay(design, o, seed):
    """A recording's commands replayed on the profile the options give (experiments.replay); the
    features of the replay and their loss against the recording's, the fit half and the held-out half."""
    from flipwalker.experiments.harness import Conditions, under
    from flipwalker.experiments.replay import features, from_mcap, loss, replay

    if o["recording"] is None:
        raise Refused("replay needs --recording FILE.mcap")
    trace = from_mcap(o["recording"])
    with under(Conditions(False, 0.0, _profile(o))):
        found = features(replay(trace, design), trace)
    goals = features(trace)
    out = {f"{part}_{k}": v for part, values in found.items() for k, v in values.items()}
    out.update(loss=loss(found["fit"], goals["fit"]), held_out_loss=loss(found["held_out"], goals["held_out"]))
    return REPLAY.result(out, DONE)


def _replay_experiment():
    from flipwalker.experiments.replay import FEATURES, PARTS

    return Experiment("replay", _factor_options() + (
        Option("recording", "recording", str, None, help="the MCAP recording whose commands are replayed "
               "(run --log, serve --log)"),),
        tuple((f"{part}_{k}", "float64") for part in PARTS for k in FEATURES)
        + (("loss", "float64"), ("held_out_loss", "float64")),
        Measure("loss", "the replay's loss against the recording (its first half of flips, in tolerances)", ""),
        _replay, "a recording's commands replayed on a calibration profile, its IMU and cell features compared "
        "(flipwalker calibrate --to FILE.mcap)")


REPLAY = register(_replay_experiment())


def _gap_edge(design, o, seed):
    from flipwalker.experiments.gap_edge import run_gap_edge

    r = run_gap_edge(design, o["start_m"], o["way"], seed)
    return GAP_EDGE.result(r.as_dict(), r.outcome)


GAP_EDGE = register(Experiment("gap_edge", (
    Option("start", "start_m", float, 0.6, "mm", MM, "start this far short of the gap's near edge", low=0.0,
           high=1.6, closed=True),
    Option("way", "way", str, "camera", help="into cross_gap's window by the odometry (the operator tells the "
           "distance once) or by the onboard camera", choices=("odometry", "camera"))),
    (("crossed", "float64"), ("handover_m", "float64"), ("placement_error_m", "float64"), ("in_window", "float64"),
     ("believed_m", "float64"), ("looks", "int64"), ("approach_s", "float64"), ("time_s", "float64"),
     ("energy_j", "float64"), ("flips_ok", "int64"), ("flips_failed", "int64")),
    Measure("crossed", "share of seeds across the gap", ""), _gap_edge,
    "from 0.3-1.5 m short of the gap into cross_gap's window by the odometry or the onboard camera, then across "
    "(docs/gap-edge.md)"))


def load_plugins() -> list:
    """Import the modules that register experiments of their own (module docstring); returns why each one
    that could not be imported or registered failed (the CLI says so in one line; a sweep names them)."""
    from importlib.metadata import entry_points

    broken = []
    for name in filter(None, (n.strip() for n in os.environ.get(PLUGINS, "").split(","))):
        try:
            importlib.import_module(name)
        except (ImportError, ValueError) as e:
            broken.append(f"{PLUGINS} names {name!r}, which cannot be imported: {e}")
    for point in entry_points(group="flipwalker.experiments"):
        try:
            point.load()
        except (ImportError, ValueError) as e:
            broken.append(f"the entry point {point.name!r} ({point.value}) cannot be loaded: {e}")
    return broken


BROKEN = load_plugins()  # sentences: the plugins that did not load

