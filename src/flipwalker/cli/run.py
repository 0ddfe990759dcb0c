"""`flipwalker run flat | cot`: the twin's measured, seeded experiments (flipwalker.experiments) over the
ground; cli/obstacles.py adds climb, step and gap to the same group.

Each command takes the design options of `flipwalker design` (cli/designs.py) and prints a table, or one
JSON object with `--json`. Millimetres and degrees at this edge; SI inside. Errors are one line on stderr
with exit code 2.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker import units
from flipwalker.cli.console import tables
from flipwalker.cli.kit import echo_json
from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, calibration_profile, fail, warn
from flipwalker.cli.experiment import Experiments
from flipwalker.cli.lengths import check_mm
from flipwalker.cli.logs import open_logs
from flipwalker.sim.terrain import TERRAINS

MODES = ("flip", "drive", "drive_stacked")  # drive_stacked: b carried on the wheeled a, not the paper's (issue 23)
SEED = Annotated[int, typer.Option(min=0, help="seed of sensor noise and biases")]
FLIP_ONLY = ("advance_per_cycle_m", "flips_ok", "flips_failed")  # rows that say nothing about a drive
AS_JSON = Annotated[bool, typer.Option("--json", help="print one JSON object")]
VIDEO = Annotated[Optional[Path], typer.Option(help="record one run's chase camera to this MP4")]

run_app = typer.Typer(cls=Experiments, no_args_is_help=True,
                      help="Measured, seeded runs of the twin (the paper's Section IV trials).")


@run_app.callback()
def robots(ctx: typer.Context, spread: Annotated[bool, typer.Option(
        "--spread/--nominal", help="--spread (the default): each seed is a physical trial, drawing the robot's "
        "frictions, masses, centres of mass, servo and motor spreads and heading from their ranges "
        "(docs/calibration.md) as well as its sensor noise; --nominal: every seed runs the mean robot (the "
        "--calibration profile's), a seed changing its sensor noise only")] = True,
        operator: Annotated[float, typer.Option(
            min=0.0, max=60.0, metavar="SECONDS",
            help="an operator waits this long between one command's end and the next, as the paper's runs "
            "were teleoperated (Fig. 5 reads 2 s; drawn per command within +-0.5 s unless --nominal); 0: the "
            "robot's own capability")] = 0.0,
        calibration: Annotated[Optional[str], typer.Option(
            metavar="FILE|NAME", help="run the robot a calibration profile describes: a JSON file `flipwalker "
            "calibrate` wrote, or a shipped name (default: paper, the shipped fit; datasheet: every factor 1, "
            "today's twin)")] = None) -> None:
    """Measured, seeded runs of the twin (the paper's Section IV trials). Each seed draws its robot
    (`--nominal`: the mean robot); `flipwalker run --operator 2 NAME ...` puts the paper's operator between
    commands."""
    from flipwalker.experiments.harness import Conditions, under

    profile = calibration_profile(calibration)
    ctx.with_resource(under(Conditions(spread, operator, profile)))  # for this command only


def mm(value) -> str:
    """Metres as millimetres to 0.1 (None: not measured, a dash)."""
    return "—" if value is None else f"{units.mm(value):.1f}"


def _check_choice(flag: str, value: str, allowed) -> None:
    if value not in allowed:
        fail(f"--{flag} {value!r}: allowed {', '.join(allowed)}")


def _table(title: str, data: dict, keys) -> None:
    from rich.table import Table

    table = Table(title=title)
    table.add_column("figure")
    table.add_column("value", justify="right")
    for key in keys:
        value = data[key]
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    tables().print(table)


def _frame_hooks(video: Optional[Path], view: bool):
    """The frame hook that records `video` and/or shows the viewer (None if neither), and their closers."""
    from flipwalker.sim.views import ChaseVideo, ViewerHook, has_display  # flipwalker.sim picks the GL back end

    looks = []
    if video is not None:
        if video.suffix.lower() != ".mp4":
            fail(f"--video {video}: the file name must end in .mp4")
        looks.append(ChaseVideo(video))
    if view:
        if not has_display():
            fail("--view needs a desktop display (DISPLAY is not set); use --video out.mp4 instead")
        looks.append(ViewerHook())
    if not looks:
        return None, []

    def hook(twin):
        for look in looks:
            look(twin)

    return hook, [look.close for look in looks]


@contextlib.contextmanager
def one_line_failures(closers):
    """Around a twin run: a diverged twin or a file that fails is one red line; the frame hooks' closers run
    after, whatever happened."""
    from flipwalker.sim import SimulationError

    try:
        yield
    except typer.Exit:  # a RuntimeError too: already said
        raise
    except SimulationError as e:
        fail(str(e))
    except (OSError, RuntimeError) as e:
        fail(f"{type(e).__name__}: {e}")
    finally:
        for close in closers:
            close()


@contextlib.contextmanager
def seeded_bars(as_json: bool, unit: str = ""):
    """Progress bars on stderr, one per run (none with `as_json`): yields track(label, scale=1), which adds
    a bar and returns its progress(done, total) (total None: done + 1, a run going on until a distance)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("{task.completed:.0f}/{task.total:.0f}" + unit), TimeElapsedColumn(),
                  console=Console(stderr=True), disable=as_json, transient=True) as bar:
        def track(label: str, scale: float = 1.0):
            task = bar.add_task(label, total=1)
            return lambda done, total: bar.update(task, completed=scale * done,
                                                  total=scale * total if total else scale * done + 1)

        yield track


def spinning(label: str, as_json: bool, work, closers=()):
    """work(progress) under a spinner that counts its runs (none with `as_json`), in one_line_failures(closers)."""
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with one_line_failures(closers), Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                                              console=Console(stderr=True), disable=as_json, transient=True) as bar:
        task = bar.add_task(label, total=None)
        return work(lambda done, _: bar.update(task, description=f"{label}: {done} runs"))


@run_app.command("flat", cls=Command)
@with_design
def flat(
    design,
    terrain: Annotated[str, typer.Option(help="ground: " + ", ".join(TERRAINS))] = "floor",
    cycles: Annotated[int, typer.Option(min=1, max=100, help="flip-walking cycles of 4 flips")] = 4,
    mode: Annotated[str, typer.Option(help="flip (flip-walk), drive (2.5 m on the wheels) or drive_stacked (the "
                                            "same with b carried on a: docs/stacked-driving.md)")] = "flip",
    distance: Annotated[Optional[float], typer.Option(
        help="run until this distance, in mm, instead of --cycles (drive: default 2500)")] = None,
    seed: SEED = 0,
    seeds: Annotated[int, typer.Option(min=1, max=100, help="repeat over this many seeds from --seed and print "
                                       "the spread (--json: every run and the summary)")] = 1,
    video: Annotated[Optional[Path], typer.Option(help="record a chase-camera MP4 here")] = None,
    view: Annotated[bool, typer.Option("--view", help="watch in the passive MuJoCo viewer, in real time")] = False,
    log: Annotated[Optional[list[Path]], typer.Option(
        metavar="FILE", help="record the run here: FILE.mcap for Foxglove, FILE.rrd for Rerun (give both: "
                             "--log run.mcap --log run.rrd)")] = None,
    csv: Annotated[Optional[Path], typer.Option(help="write the scalar channels here, a row per gait tick")] = None,
    as_json: AS_JSON = False,
) -> None:
    """Flip-walk (or drive) Model L or S, or any variant, on the epoxy floor (or --terrain) and print the
    measured figures."""
    _check_choice("terrain", terrain, TERRAINS)
    _check_choice("mode", mode, MODES)
    check_mm("distance", distance, 50.0, zero_allowed=False)
    if seeds > 1 and (video is not None or view or log or csv is not None):
        fail("--seeds: record, log or view one run at a time (leave out --video, --view, --log and --csv)")
    hook, closers = _frame_hooks(video, view)
    recorder = open_logs(log, csv, {"model": design.name, "terrain": terrain, "mode": mode, "seed": seed})
    if recorder is not None:
        recorder.on_stop = warn  # a full disk ends the file cleanly: one line, and the run goes on
        closers.append(recorder.close)
    from flipwalker import experiments

    results = []
    with seeded_bars(as_json) as track:
        for run_seed in range(seed, seed + seeds):
            what = "flip-walking" if mode == "flip" else "driving"
            progress = track(what if seeds == 1 else f"{what}, seed {run_seed}", 1.0 if mode == "flip" else 1000.0)
            with one_line_failures(closers):
                if mode != "flip":
                    result = experiments.run_drive(design, distance=units.from_mm(distance or 2500.0), seed=run_seed,
                                                   terrain=terrain, frame_hook=hook, progress=progress,
                                                   recorder=recorder, stacked=mode == "drive_stacked")
                else:
                    result = experiments.run_flip(design, cycles=cycles, seed=run_seed, terrain=terrain,
                                                  distance=None if distance is None else units.from_mm(distance),
                                                  frame_hook=hook, progress=progress, recorder=recorder)
            results.append(result.as_dict())
    if seeds > 1:
        _print_spread(design, terrain, mode, results, as_json)
        return
    data = results[0]
    if as_json:
        echo_json(data)
        return
    keys = ("segment_length_m", "speed_bl_per_s", "advance_per_cycle_m", "distance_m", "flips_ok", "flips_failed",
            "cost_of_transport", "energy_j", "sim_seconds", "wall_seconds", "max_joint_error_m", "outcome")
    _table(f"FlipWalker {design.name} on the {terrain}: {mode}, seed {seed}", data,
           [k for k in keys if mode == "flip" or k not in FLIP_ONLY])


def span(results: list, key: str) -> list:
    """[lowest, highest] of `key` over the runs."""
    values = [r[key] for r in results]
    return [min(values), max(values)]


def spread(results: list) -> dict:
    """How a set of seeded runs came out: how many ended done (with the rate's 95 % interval), the range of
    the figures that matter, and the speed's mean with the 95 % interval of the mean."""
    from flipwalker.experiments.harness import mean_interval, rate_interval

    done = sum(r["outcome"] == "done" for r in results)
    return {"runs": len(results), "done": done, "done_interval_95": list(rate_interval(done, len(results))),
            "flips_failed": sum(r["flips_failed"] for r in results),
            "advance_per_cycle_m": span(results, "advance_per_cycle_m"),
            "speed_bl_per_s": span(results, "speed_bl_per_s"),
            "speed_bl_per_s_mean_95": list(mean_interval([r["speed_bl_per_s"] for r in results])),
            "max_joint_error_m": max(r["max_joint_error_m"] for r in results),
            "failures": {r["seed"]: r["outcome"] for r in results if r["outcome"] != "done"}}


def _print_spread(design, terrain, mode, results, as_json):
    summary = spread(results)
    if as_json:
        echo_json({"summary": summary, "runs": results})
        return
    seeds = f"seeds {results[0]['seed']}-{results[-1]['seed']}"
    low, high = summary["done_interval_95"]
    mean, lo, hi = summary["speed_bl_per_s_mean_95"]
    lines = [f"FlipWalker {design.name} on the {terrain}, {mode}, {seeds}: {summary['done']} of {summary['runs']} "
             f"done ({100 * low:.0f}-{100 * high:.0f} % at 95 %), {summary['flips_failed']} flips failed; mean speed "
             f"{mean:.3f} BL/s ({lo:.3f}-{hi:.3f} at 95 %)",
             "  advance per cycle %.4f-%.4f m (%.3f-%.3f segment lengths), %.3f-%.3f BL/s, joint error <= %.3f mm" % (
                 *summary["advance_per_cycle_m"], *(a / design.segment_length for a in summary["advance_per_cycle_m"]),
                 *summary["speed_bl_per_s"], units.mm(summary["max_joint_error_m"]))]
    lines += [f"  seed {k}: {v}" for k, v in summary["failures"].items()]
    typer.echo("\n".join(lines))


@run_app.command("cot", cls=Command)
@with_design
def cot(design, seed: SEED = 0,
        seeds: Annotated[int, typer.Option(min=1, max=100, help="repeat over this many seeds from --seed and print "
                                           "the mean and spread (--json: every run and the summary)")] = 1,
        as_json: AS_JSON = False) -> None:
    """Predict the cost of transport over 2.5 m, flipping and driving, beside the paper's figures (which
    are Model L's): flipping as the robot can ("flip") and as the paper's teleoperated run went, an operator
    waiting between flips ("operated": `run --operator S`, else the --calibration profile's operator_pause_s,
    else Fig. 5's 2 s), and at Fig. 5's 2 s between flips ("fig5": the paper does not give its CoT run's pace;
    the operated run where that is its wait).

    No --video: these are several runs, flip-walks and a drive; `run flat --video` records any one
    (`--distance 2500`, with `run --operator S` for an operator, or `--mode drive`)."""
    from flipwalker import experiments
    from flipwalker.experiments.harness import of

    def work(progress):
        runs = []
        for s in range(seed, seed + seeds):
            runs.append(experiments.cost_of_transport(design, seed=s))
            progress(len(runs), None)  # seeds done
        return runs

    runs = spinning("predicting the cost of transport, flipping and driving", as_json, work)
    data = runs[0] if seeds == 1 else {"summary": cot_spread(runs), "runs": runs}
    if as_json:
        echo_json(data)
    elif seeds > 1:
        typer.echo(f"Cost of transport, FlipWalker {design.name}, 2.5 m of floor, seeds {seed}-{seed + seeds - 1} "
                   "(twin: prediction; mean, range):")
        for mode, r in data["summary"].items():
            (low, high), (slow, fast) = r["twin_cot"], r["twin_speed_bl_per_s"]
            typer.echo(f"  {mode}: {of(r['done'], r['runs'], 'done')}; CoT {r['mean_twin_cot']:.2f} ({low:.2f}-{high:.2f}), "
                       f"the paper's {r['paper_cot']:.2f}: {100 * r['gap']:+.0f} %; {r['mean_speed_bl_per_s']:.3f} "
                       f"({slow:.3f}-{fast:.3f}) BL/s, the paper's {_bl_s(r['paper_speed_bl_per_s'])}")
    else:
        _cot_table(design, data)


def cot_spread(runs: list) -> dict:
    """Per mode over the seeds' cost_of_transport(): how many ran done, the mean and range of the CoT and the
    speed, and the mean's gap to the paper."""
    out = {}
    for mode in runs[0]:
        rows = [r[mode] for r in runs]
        mean = sum(r["twin_cot"] for r in rows) / len(rows)
        out[mode] = {"runs": len(rows), "done": sum(r["outcome"] == "done" for r in rows),
                     "mean_twin_cot": mean, "twin_cot": span(rows, "twin_cot"), "paper_cot": rows[0]["paper_cot"],
                     "gap": mean / rows[0]["paper_cot"] - 1.0,
                     "mean_speed_bl_per_s": sum(r["twin_speed_bl_per_s"] for r in rows) / len(rows),
                     "twin_speed_bl_per_s": span(rows, "twin_speed_bl_per_s"),
                     "paper_speed_bl_per_s": rows[0]["paper_speed_bl_per_s"]}
    return out


def _bl_s(speed) -> str:
    """A paper's speed, BL/s, or a dash where the paper gives none (the CoT run at Fig. 5's pace)."""
    return "—" if speed is None else f"{speed:.2f}"


def _cot_table(design, data: dict) -> None:
    from rich.table import Table

    table = Table(title=f"Cost of transport, FlipWalker {design.name}, 2.5 m of floor (twin: prediction)")
    for col in ("mode", "twin CoT", "paper CoT", "gap", "twin BL/s", "paper BL/s", "idle J", "motors J"):
        table.add_column(col, justify="right")
    for mode, r in data.items():
        label = {"operated": f"flip, operator {r['operator_seconds']:.0f} s of {r['sim_seconds']:.0f} s",
                 "fig5": f"flip at Fig. 5's pace, operator {r['operator_seconds']:.0f} s"}.get(mode, mode)
        table.add_row(label, f"{r['twin_cot']:.2f}", f"{r['paper_cot']:.2f}", f"{r['gap']:+.0%}",
                      f"{r['twin_speed_bl_per_s']:.2f}", _bl_s(r["paper_speed_bl_per_s"]),
                      f"{r['idle_energy_j']:.0f}", f"{r['motor_energy_j']:.0f}")
    tables().print(table)


def register(app: typer.Typer) -> None:
    """Add `run` (with the obstacles' commands) to the root app."""
    from flipwalker.cli import obstacles  # noqa: F401  (its commands join run_app)

    app.add_typer(run_app, name="run")
