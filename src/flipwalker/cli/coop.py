"""`flipwalker run coop`: two robots in one world climb the stage or the slotted frame (Section IV-B), beside
one robot alone on the same obstacle (flipwalker.experiments.coop). Millimetres at this edge; SI inside."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker import units
from flipwalker.cli.kit import echo_json
from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, fail
from flipwalker.cli.lengths import check_mm
from flipwalker.cli.run import AS_JSON, SEED, _check_choice, _frame_hooks, mm, run_app, seeded_bars


def coop(
    design,
    obstacle: Annotated[str, typer.Option(help="stage (the paper's 80 mm) or frame (the paper's slotted "
                                               "wood frame, Fig. 8)")] = "stage",
    height: Annotated[Optional[float], typer.Option(help="the obstacle's height in mm (default: the paper's)")] = None,
    seed: SEED = 0,
    seeds: Annotated[int, typer.Option(min=1, max=100, help="repeat over this many seeds from --seed")] = 1,
    video: Annotated[Optional[Path], typer.Option(help="record the climber's chase camera to this MP4")] = None,
    sensed: Annotated[bool, typer.Option("--sensed", help="the planner is told no height and no distance: it "
                                         "senses the face (the wheels stall) and the height (the climber's "
                                         "IMUs); the stage only. --height still sets the twin's stage")] = False,
    as_json: AS_JSON = False,
) -> None:
    """Two robots climb together: the assistant drives to the face and lies as a ramp (flat, or stacked where
    the step left would pass eq. (3)'s h), the climber flip-walks over it onto the top, the assistant then
    tries alone. One robot alone tries the same obstacle; where it climbs it, the lowest height found that it
    fails is run with two robots too (not with --sensed: experiments.coop_sensing). Exits 1 if a cooperative
    climb failed (after printing)."""
    from flipwalker.experiments import coop as experiment
    from flipwalker.experiments import coop_sensing
    from flipwalker.sim import SimulationError
    from flipwalker.sim.terrain import Step

    _check_choice("obstacle", obstacle, experiment.OBSTACLES)
    check_mm("height", height, Step.MAX_HEIGHT, zero_allowed=False)
    if seeds > 1 and video is not None:
        fail("--seeds: record one run at a time (leave out --video)")
    if sensed and obstacle != "stage":
        fail("--sensed: the stage only (a stacked ramp needs the height before the climb that senses it)")
    trial = coop_sensing.run_sensed if sensed else experiment.coop_trial
    hook, closers = _frame_hooks(video, False)
    follow = None if hook is None else (lambda world: hook(world.robots[1]))  # the climber
    runs = []
    with seeded_bars(as_json) as track:
        for run_seed in range(seed, seed + seeds):
            try:
                runs.append(trial(
                    design, obstacle, None if height is None else units.from_mm(height), run_seed, follow,
                    track(f"two robots at the {obstacle}, seed {run_seed}")))
            except SimulationError as e:
                fail(str(e))
            finally:
                for close in closers:
                    close()
    ok = all(r["success"] for r in runs) and all(r["lowest_failed"] is None or r["lowest_failed"]["coop"]["success"]
                                                 for r in runs)
    if as_json:
        echo_json(runs[0] if seeds == 1 else {
            "success": all(r["success"] for r in runs), "single_robot_success": any(r["single_robot_success"] for r in runs),
            "successes": sum(r["success"] for r in runs), "runs": runs})
    else:
        for r in runs:
            _say(r)
    if not ok:
        raise typer.Exit(1)


def _line(r: dict, what: str) -> str:
    from flipwalker.report.cooperation import assistant

    two = "the climber is on top" if r["success"] else f"the climber is not on top ({r['outcome']})"
    return f"{what} {mm(r['height_m'])} mm, seed {r['seed']}: two robots (ramp {r['ramp']}): {two}, {assistant(r)}"


def _say(r: dict) -> None:
    from flipwalker.report.cooperation import alone

    waits = f" (the operator's waits {r['operator_seconds']:.1f} s of it)" if r.get("operator_seconds") else ""
    typer.echo(_line(r, f"FlipWalker {r['model']} x 2, {r['obstacle']}") + f" in {r['sim_seconds']:.1f} s{waits}")
    if r.get("sensed"):
        ahead, true = (", ".join(f"{mm(a)} mm" for a in r[k]) for k in ("sensed_ahead_m", "true_ahead_m"))
        typer.echo(f"  sensed: height {mm(r['sensed_height_m'])} mm (true {mm(r['height_m'])} mm), distances to "
                   f"the face {ahead} (true {true})")
    for robot, name, start, end, outcome in r["phases"]:
        typer.echo(f"  {start:5.1f}-{end:5.1f} s  {('assistant', 'climber')[robot]}: {name}: {outcome}")
    typer.echo(f"  {alone(r['single_robot'])}")
    low = r["lowest_failed"]
    if low is not None:
        typer.echo(f"  lowest stage one robot fails: {mm(low['height_m'])} mm ({alone(low['single_robot'])}); there, "
                   + _line(low["coop"], "at").split(": ", 1)[1])


def register(app: typer.Typer) -> None:
    """Add `run coop` to `run` (cli/run.py's group)."""
    run_app.command("coop", cls=Command)(with_design(coop))
