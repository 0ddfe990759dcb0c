"""`flipwalker run climb` and `flipwalker run step`: the twin's climbing experiments (flipwalker.climbs).

Millimetres at this edge; SI inside. Without a height each command searches the highest that works.
"""

from __future__ import annotations

import json
from typing import Annotated, Optional

import typer

from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, fail
from flipwalker.sim.terrain import SURFACES

GROUND = Annotated[str, typer.Option("--terrain", help="the ground's surface: " + ", ".join(SURFACES))]


def mm(value) -> str:
    """Metres as millimetres to 0.1 (None: not measured, a dash)."""
    return "—" if value is None else f"{1e3 * value:.1f}"


def _measure(design, as_json: bool, label: str, one, search):
    """one() if it is not None, else search(progress) under a spinner, with eq. (3)'s h and the paper's
    h_trial added (model_h_m, trial_h_m). Printed as JSON (and None returned) with `as_json`; a diverged
    twin is one red line."""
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
        return None
    return data


def _check_ground(terrain: str) -> None:
    if terrain not in SURFACES:
        fail(f"--terrain {terrain!r}: a climb or a step stands on a flat ground: {', '.join(SURFACES)}")


def _paper(data: dict) -> str:
    return f"  eq. (3): {mm(data['model_h_m'])} mm; the paper's trial: {mm(data['trial_h_m'])} mm"


def register(run_app: typer.Typer) -> None:
    """Add `climb` and `step` to the `run` group."""

    @run_app.command("climb", cls=Command)
    @with_design
    def climb(
        design,
        terrain: GROUND = "floor",
        drop: Annotated[Optional[float], typer.Option(
            help="one climb from a ledge this many mm above the floor; default: search the highest h")] = None,
        seed: Annotated[int, typer.Option(help="seed of sensor noise and biases")] = 0,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    ) -> None:
        """Measure eq. (3)'s climbing height h in the twin: the trailing segment hangs off a ledge and flips up.

        h: the leading segment's hinge interface centre above the floor, measured on the settled pose.

        The search raises the ledge 10 mm at a time until a climb fails, then bisects to 0.5 mm.
        """
        from flipwalker import climbs
        from flipwalker.sim.terrain import Ledge

        _check_ground(terrain)
        if drop is not None and not 0 <= drop <= 1e3 * Ledge.MAX_DROP:
            fail(f"--drop {drop:g} mm: allowed 0 to {1e3 * Ledge.MAX_DROP:g} mm")
        data = _measure(design, as_json, "climbing flips from higher and higher ledges",
                        None if drop is None else lambda: climbs.run_climb(design, drop / 1000.0, seed, terrain),
                        lambda progress: climbs.measured_climbing_height(design, seed, progress=progress,
                                                                         ground=terrain))
        if data is None:
            return
        if drop is not None:
            hang = "—" if data["hang_deg"] is None else f"{data['hang_deg']:.1f}"
            typer.echo(f"FlipWalker {design.name}, ledge {drop:g} mm: h = {mm(data['climb_height_m'])} mm, "
                       f"hanging {hang} deg: {'climbed' if data['climbed'] else 'did not climb'} ({data['outcome']})")
        else:
            typer.echo(f"FlipWalker {design.name}: the twin climbs to h = {mm(data['climb_height_m'])} mm "
                       f"and fails at {mm(data['failed_height_m'])} mm ({data['failure']}), {len(data['runs'])} runs")
        typer.echo(_paper(data))

    @run_app.command("step", cls=Command)
    @with_design
    def step(
        design,
        terrain: GROUND = "floor",
        height: Annotated[Optional[float], typer.Option(
            help="one walk at a step this many mm high; default: search the highest step")] = None,
        approach: Annotated[float, typer.Option(
            help="mm between the robot's front and the step's face, for one walk (the search tries 0, 40, 80 "
                 "and 120)")] = 80.0,
        seed: Annotated[int, typer.Option(help="seed of sensor noise and biases")] = 0,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    ) -> None:
        """Flip-walk up a step from the floor with the plain 4-step cycle, until both segments lie on top.

        The search raises the step 10 mm at a time from each approach until a walk fails, then bisects to 1 mm.
        """
        from flipwalker import climbs
        from flipwalker.sim.terrain import Step

        _check_ground(terrain)
        if height is not None and not 0 < height <= 1e3 * Step.MAX_HEIGHT:
            fail(f"--height {height:g} mm: allowed above 0 up to {1e3 * Step.MAX_HEIGHT:g} mm")
        if not 0 <= approach <= 500:
            fail(f"--approach {approach:g} mm: allowed 0 to 500 mm")
        data = _measure(design, as_json, "walks up higher and higher steps",
                        None if height is None else
                        lambda: climbs.run_step(design, height / 1000.0, approach / 1000.0, seed, ground=terrain),
                        lambda progress: climbs.highest_step(design, seed, progress=progress, ground=terrain))
        if data is None:
            return
        if height is not None:
            typer.echo(f"FlipWalker {design.name}, step {height:g} mm, {approach:g} mm ahead: "
                       f"{'climbed' if data['climbed'] else 'did not climb'} in {data['flips_ok']} flips "
                       f"({data['outcome']})")
        else:
            tries = ", ".join(f"{1e3 * a:g} mm: {mm(h)}" for a, h in data["by_approach"].items())
            approach_mm = "—" if data["approach_m"] is None else f"{1e3 * data['approach_m']:g}"
            typer.echo(f"FlipWalker {design.name}: walks onto a {mm(data['height_m'])} mm step from {approach_mm} mm "
                       f"ahead and fails at {mm(data['failed_height_m'])} mm ({data['failure']}); highest by "
                       f"approach: {tries}; {len(data['runs'])} runs")
        typer.echo(_paper(data))
