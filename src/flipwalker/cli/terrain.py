"""`flipwalker run terrain | course`: the paper's trial surfaces and Fig. 6a's course (experiments.terrain).

Pass: the robot's rear end crosses a line 2 m ahead (the course: its end) within the stated limit. One run
prints its figures (exit 1 if it did not pass); --seeds N prints the success count and the means. Millimetres
at this edge; SI inside.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker import units
from flipwalker.cli.kit import echo_json
from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, fail
from flipwalker.cli.lengths import check_mm
from flipwalker.cli.run import (AS_JSON, SEED, _check_choice, _frame_hooks, _table, one_line_failures, run_app,
                                seeded_bars)
from flipwalker.experiments.harness import of
from flipwalker.experiments.terrain import SURFACES, WAYS  # MuJoCo loads only when a run builds its twin
MODE = Annotated[str, typer.Option(help="flip (the flip-walk cycle), drive (the wheels at full duty) or travel "
                                           "(the maneuver: wheels where they carry it, flips elsewhere)")]
DOING = {"flip": "flip-walking", "drive": "driving", "travel": "travelling"}
PLATE = Annotated[bool, typer.Option("--plate", help="fit the snow trial's flexible contact plate under each "
                                     "segment (Section IV-B; adds its mass)")]
SEEDS = Annotated[int, typer.Option(min=1, max=100, help="repeat over this many seeds from --seed and print the "
                                    "success count (--json: every run and the summary)")]
VIDEO = Annotated[Optional[Path], typer.Option(help="record a chase-camera MP4 here (one seed)")]
KEYS = ("success", "time_to_line_s", "advance_m", "line_m", "limit_s", "speed_bl_per_s", "energy_j",
        "cost_of_transport", "flips_ok", "flips_failed", "tip_depth_m", "wheel_contact", "sim_seconds", "wall_seconds",
        "outcome")


def _trials(design, where: str, mode: str, seed: int, seeds: int, video, as_json: bool, one) -> None:
    """one(seed, frame_hook, progress) per seed under a progress bar, then a table (one seed) or the summary."""
    from flipwalker.experiments.terrain import summary

    _check_choice("mode", mode, WAYS)
    if seeds > 1 and video is not None:
        fail("--seeds: record one run at a time (leave out --video)")
    hook, closers = _frame_hooks(video, False)
    results = []
    what = f"{DOING[mode]} on the {where}"
    with seeded_bars(as_json, " mm") as track, one_line_failures(closers):
        for run_seed in range(seed, seed + seeds):
            results.append(one(run_seed, hook, track(what if seeds == 1 else f"{what}, seed {run_seed}", 1e3)))
    title = f"FlipWalker {results[0].model} on the {where}{' with the plate' if results[0].plate else ''}, {mode}"
    if seeds == 1:
        data = results[0].as_dict()
        if as_json:
            echo_json(data)
        else:
            _table(f"{title}, seed {seed}", data, KEYS)
        if not data["success"]:
            raise typer.Exit(1)
        return
    s = summary(results)
    if as_json:
        echo_json({"summary": s, "runs": [r.as_dict() for r in results]})
        return
    typer.echo(f"{title}, seeds {seed}-{seed + seeds - 1}: {of(s['successes'], s['runs'], 'reached the line')} "
               f"{results[0].line_m:.2f} m ahead within {results[0].limit_s:.0f} s")
    typer.echo(f"  mean {figure(s['mean_speed_bl_per_s'], '%.3f')} BL/s, {figure(s['mean_energy_j'], '%.0f')} J, "
               f"CoT {figure(s['mean_cost_of_transport'], '%.2f')}; time to the line "
               f"{figure(s['mean_time_to_line_s'], '%.1f')} s; leg tips down to {units.mm(s['max_tip_depth_m']):.0f} mm, "
               f"wheels touching {s['mean_wheel_contact']:.0%} of the time")
    for k, v in s["failures"].items():
        typer.echo(f"  seed {k}: {v}")


def figure(value, form: str) -> str:
    """A mean as `form`, or a dash where no run gave one."""
    return "—" if value is None else form % value


def terrain(design, surface: Annotated[str, typer.Option(help="the trial surface: " + ", ".join(SURFACES))] = "grass",
            plate: PLATE = False, mode: MODE = "flip",
            snow_depth: Annotated[Optional[float], typer.Option(
                help="mm of loose snow over the frozen ground (snow only; default 100)")] = None,
            seed: SEED = 0, seeds: SEEDS = 1, video: VIDEO = None, as_json: AS_JSON = False) -> None:
    """Flip-walk or drive on one of the paper's trial surfaces (Section IV-B) until the rear end crosses a
    line 2 m ahead, within twice the time the paper's 0.2 BL/s needs."""
    from flipwalker.experiments.terrain import run_terrain
    from flipwalker.sim.terrain import Snow

    _check_choice("surface", surface, SURFACES)
    check_mm("snow_depth", snow_depth, Snow.MAX_DEPTH, zero_allowed=False)
    if snow_depth is not None and surface != "snow":
        fail(f"--snow-depth: the {surface} has no snow (use --surface snow)")
    depth = None if snow_depth is None else units.from_mm(snow_depth)
    where = surface if depth is None else f"snow, {snow_depth:g} mm deep"
    _trials(design, where, mode, seed, seeds, video, as_json,
            lambda s, hook, progress: run_terrain(design, surface, mode, s, plate, hook, progress, snow_depth=depth))


def course(design, plate: PLATE = False, mode: MODE = "flip",
           layout: Annotated[str, typer.Option(help="course: Fig. 6a's grass, rocks, marble; patchy: a floor with "
                                                    "a metre of rocks across it")] = "course",
           seed: SEED = 0, seeds: SEEDS = 1, video: VIDEO = None, as_json: AS_JSON = False) -> None:
    """A course of surfaces in a row, a metre each: Fig. 6a's (grass, river rocks, marble stones) or a patchy
    floor; flip-walk, drive or travel until the rear end leaves the last, within twice the time the paper's
    0.2 BL/s needs."""
    from flipwalker.experiments import terrain as trials
    from flipwalker.sim.terrain import LAYOUTS

    _check_choice("layout", layout, LAYOUTS)
    _trials(design, "course" if layout == "course" else "patchy floor", mode, seed, seeds, video, as_json,
            lambda s, hook, progress: trials.run_course(design, trials.MOVES[mode], s, plate, hook, progress, layout))


def register(app: typer.Typer) -> None:
    """Add `run terrain` and `run course` to `run` (cli.run's group)."""
    for name, command in (("terrain", terrain), ("course", course)):
        run_app.command(name, cls=Command)(with_design(command))
