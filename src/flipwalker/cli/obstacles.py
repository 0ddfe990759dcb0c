"""`flipwalker run climb | step | gap`: the twin's obstacles - eq. (3)'s ledge, a step, the gap of Fig. 5.

Each prints a line per result with eq. (3) and the paper's trial beside it, or one JSON object with
`--json`; one run that fails exits 1 after printing, so scripts can tell. Millimetres at this edge.
"""

from __future__ import annotations

import json
from typing import Annotated, Optional

import typer

from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, fail
from flipwalker.cli.run import AS_JSON, MODES, SEED, _check_choice, _check_mm, mm, run_app
from flipwalker.sim.terrain import SURFACES

GROUND = Annotated[str, typer.Option("--terrain", help="the ground's surface: " + ", ".join(SURFACES))]

def _check_ground(terrain: str) -> None:
    if terrain not in SURFACES:
        fail(f"--terrain {terrain!r}: a climb or a step stands on a flat ground: {', '.join(SURFACES)}")


def _measure(design, as_json: bool, label: str, one, search):
    """one() if it is not None, else search(progress) under a spinner, with eq. (3)'s h and the paper's
    h_trial added (model_h_m, trial_h_m). Printed as JSON (and None returned) with `as_json`; a diverged
    twin is one red line. One run that did not climb exits 1 (after printing): scripts can tell."""
    from flipwalker.design.climbing import climbing_height
    from flipwalker.sim import SimulationError

    try:
        if one is not None:
            data = one().as_dict()
        else:
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                          disable=as_json, transient=True) as bar:
                task = bar.add_task(label, total=None)
                data = search(lambda done, _: bar.update(task, description=f"{label}: {done} runs"))
    except SimulationError as e:
        fail(str(e))
    data["model_h_m"] = climbing_height(design)
    data["trial_h_m"] = design.trial.h_trial if design.trial else None
    if as_json:
        typer.echo(json.dumps(data))
        _exit_if_failed(one, data)
        return None
    return data


def _exit_if_failed(one, data) -> None:
    if one is not None and not data["climbed"]:
        raise typer.Exit(1)


def _say(line: str, data: dict, one=None) -> None:
    """The result's line, eq. (3) and the trial beside it; exit 1 if this one run (`one`) did not climb."""
    typer.echo(line)
    typer.echo(f"  eq. (3): {mm(data['model_h_m'])} mm; the paper's trial: {mm(data['trial_h_m'])} mm")
    _exit_if_failed(one, data)


@run_app.command("climb", cls=Command)
@with_design
def climb(
    design,
    terrain: GROUND = "floor",
    drop: Annotated[Optional[float], typer.Option(
        help="one climb from a ledge this many mm above the floor; default: search the highest h")] = None,
    seed: SEED = 0,
    as_json: AS_JSON = False,
) -> None:
    """Measure eq. (3)'s climbing height h in the twin: the trailing segment hangs off a ledge and flips up.

    h: the leading segment's hinge interface centre above the floor, measured on the settled pose.

    The search raises the ledge 10 mm at a time until a climb fails, then bisects to 0.5 mm.
    """
    from flipwalker import experiments
    from flipwalker.sim.terrain import Ledge

    _check_ground(terrain)
    _check_mm("drop", drop, Ledge.MAX_DROP, zero_allowed=True)
    data = _measure(design, as_json, "climbing flips from higher and higher ledges",
                    None if drop is None else lambda: experiments.run_climb(design, drop / 1000.0, seed, terrain),
                    lambda progress: experiments.measured_climbing_height(design, seed, progress=progress,
                                                                          ground=terrain))
    if data is None:
        return
    if drop is not None:
        hang = "—" if data["hang_deg"] is None else f"{data['hang_deg']:.1f}"
        _say(f"FlipWalker {design.name}, ledge {drop:g} mm: h = {mm(data['climb_height_m'])} mm, hanging {hang} "
             f"deg: {'climbed' if data['climbed'] else 'did not climb'} ({data['outcome']})", data, drop)
    else:
        _say(f"FlipWalker {design.name}: the twin climbs to h = {mm(data['climb_height_m'])} mm and fails at "
             f"{mm(data['failed_height_m'])} mm ({data['failure']}), {len(data['runs'])} runs", data)


@run_app.command("step", cls=Command)
@with_design
def step(
    design,
    terrain: GROUND = "floor",
    height: Annotated[Optional[float], typer.Option(
        help="a step this many mm high; default: search the highest step")] = None,
    approach: Annotated[Optional[str], typer.Option(
        help="mm between the robot's front and the step's face, or 'random' (each try's seed draws 0-600 mm); "
             "default: random, and 80 with --plain")] = None,
    plain: Annotated[bool, typer.Option(
        "--plain", help="the plain 4-step cycle from a placed start (the paper's trials), not the maneuver")] = False,
    seed: SEED = 0,
    seeds: Annotated[int, typer.Option(min=1, max=100, help="random approaches, seeds from --seed on")] = 5,
    as_json: AS_JSON = False,
) -> None:
    """Up a step from the floor by the climb_step maneuver: drive until the wheels stall against the face,
    back off to the start distance that climbs, flip-walk up.

    From random approaches a height counts as climbed where at least 4 of 5 tries climb it (all of fewer);
    the search raises the step from 20 mm, 10 mm at a time, until a height fails, then bisects to 1 mm.
    With --plain the cycle starts where it is put, and the search tries 0, 40, 80 and 120 mm ahead.
    """
    from flipwalker import experiments
    from flipwalker.experiments import step as steps
    from flipwalker.sim.terrain import Step

    _check_ground(terrain)
    _check_mm("height", height, Step.MAX_HEIGHT, zero_allowed=False)
    at = _approach(approach, plain, height)
    h = None if height is None else height / 1000.0
    if plain:
        one = None if h is None else lambda: experiments.run_step(design, h, at, seed, ground=terrain)
        search = lambda progress: experiments.highest_step(design, seed, progress=progress, ground=terrain)  # noqa: E731
    else:
        tries = range(seed, seed + seeds)
        one = None if h is None else (
            (lambda: steps.step_from_anywhere(design, h, tries, terrain)) if at is None else
            (lambda: experiments.run_step(design, h, at, seed, ground=terrain, maneuver=True)))
        search = lambda progress: steps.highest_step_from_anywhere(design, tries, ground=terrain,  # noqa: E731
                                                                   progress=progress)
    data = _measure(design, as_json, "climbs higher and higher steps", one, search)
    if data is not None:
        _say(_step_line(design.name, data, height, at), data, one)


def _approach(text, plain: bool, height) -> float | None:
    """--approach in m (None: random), checked against --plain and a search."""
    if text is None or text == "random":
        if plain and text == "random":
            fail("--approach random: the plain cycle starts where it is put; give --approach in mm")
        return 0.08 if plain else None
    try:
        value = float(text)
    except ValueError:
        fail(f"--approach {text!r}: a distance in mm, or 'random'")
    _check_mm("approach", value, 0.6, zero_allowed=True)
    if height is None and not plain:
        fail("--approach: the maneuver's search draws random approaches; give --height for one approach")
    return value / 1000.0


def _step_line(name: str, data: dict, height, at) -> str:
    """The one-line result of `run step`, for a try, the tries at one height, or a search."""
    if "tries" in data:
        return (f"FlipWalker {name}: climb_step climbs a {mm(data['height_m'])} mm step from "
                f"{data['successes']} of {len(data['seeds'])} random approaches and fails at "
                f"{mm(data['failed_height_m'])} mm ({data['failed_successes']} of {len(data['seeds'])}); "
                f"{sum(len(t['runs']) for t in data['tries'])} runs")
    if "successes" in data:
        where = ", ".join(f"{1e3 * a:.0f}" for a in data["approaches_m"])
        return (f"FlipWalker {name}, step {height:g} mm, climb_step from {where} mm ahead: "
                f"{'climbed' if data['climbed'] else 'did not climb'} ({data['successes']} of {len(data['seeds'])} "
                f"tries climbed)")
    if "by_approach" in data:
        tries = ", ".join(f"{1e3 * a:g} mm: {mm(h)}" for a, h in data["by_approach"].items())
        approach_mm = "—" if data["approach_m"] is None else f"{1e3 * data['approach_m']:g}"
        return (f"FlipWalker {name}: the plain cycle walks onto a {mm(data['height_m'])} mm step from "
                f"{approach_mm} mm ahead and fails at {mm(data['failed_height_m'])} mm ({data['failure']}); "
                f"highest by approach: {tries}; {len(data['runs'])} runs")
    how = "climb_step" if data["how"] == "climb_step" else "the plain cycle"
    return (f"FlipWalker {name}, step {height:g} mm, {1e3 * at:g} mm ahead, {how}: "
            f"{'climbed' if data['climbed'] else 'did not climb'} in {data['flips_ok']} flips ({data['outcome']})"
            + ("\n" + _timeline(data["phases"]) if data["phases"] else ""))


def _timeline(phases: list) -> str:
    """A maneuver's or a script's phases, a line each: start-end s, name, outcome."""
    return "\n".join(f"  {start:5.1f}-{end:5.1f} s  {name}: {outcome}" for name, start, end, outcome in phases)


@run_app.command("gap", cls=Command)
@with_design
def gap(
    design,
    width: Annotated[Optional[float], typer.Option(
        help="gap width in mm (the paper's 180); default: the paper's, and a scan of widths")] = None,
    mode: Annotated[str, typer.Option(help="flip (the paper's sequence, scripted) or drive (the wheels alone)")] = "flip",
    seed: SEED = 0,
    as_json: AS_JSON = False,
) -> None:
    """Cross a gap (Fig. 5): flip to a bridge, reposition, flip onto the far side; or drive, which falls in.

    Without --width: the paper's 180 mm, then the same script at 100 to 260 mm. One try that does not cross
    exits 1 (after printing).
    """
    from flipwalker import experiments
    from flipwalker.sim import SimulationError
    from flipwalker.sim.terrain import Gap

    _check_choice("mode", mode, MODES)
    _check_mm("width", width, Gap.MAX_WIDTH, zero_allowed=False)
    try:
        one = experiments.run_gap(design, None if width is None else width / 1000.0, seed, mode).as_dict()
        scan = None if width is not None or mode == "drive" else experiments.gap_widths(design, seed=seed)
    except SimulationError as e:
        fail(str(e))
    if as_json:
        typer.echo(json.dumps({**one, "scan": scan}))
    else:
        typer.echo(f"FlipWalker {design.name}, {1e3 * one['width_m']:g} mm gap, {mode}: "
                   f"{'crossed' if one['crossed'] else 'did not cross'} in {one['sim_seconds']:.1f} s ({one['outcome']})")
        typer.echo(_timeline(one["phases"]))
        if scan is not None:
            typer.echo("  the same script crosses: " + (", ".join(f"{1e3 * w:g} mm" for w in scan["crossed"]) or
                                                        "no width") + f" (of {len(scan['runs'])} tried)")
    if not one["crossed"]:
        raise typer.Exit(1)
