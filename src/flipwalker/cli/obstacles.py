"""`flipwalker run climb | step | gap`: the twin's obstacles - eq. (3)'s ledge, a step, the gap of Fig. 5.

Each prints a line per result with eq. (3) and the paper's trial beside it, or one JSON object with
`--json`; one run (or the tries over --seeds, by harness.holds) that fails exits 1 after printing, so scripts
can tell. `--video` records one run's chase camera. Millimetres at this edge.
"""

from __future__ import annotations

from typing import Annotated, Optional

import typer
from rich.markup import escape

from flipwalker import protocol, units
from flipwalker.cli.kit import echo_json
from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, err, fail
from flipwalker.cli.lengths import check_mm
from flipwalker.cli.run import AS_JSON, MODES, SEED, VIDEO, _check_choice, _frame_hooks, mm, run_app, spinning
from flipwalker.experiments.harness import of, over_seeds
from flipwalker.sim.terrain import SURFACES

GROUND = Annotated[str, typer.Option("--terrain", help="the ground's surface: " + ", ".join(SURFACES))]
TRIES = "tries, seeds from --seed on; at least 80 % must succeed, rounded up (4 of 5, 2 of 2)"


def _check_ground(terrain: str) -> None:
    if terrain not in SURFACES:
        fail(f"--terrain {terrain!r}: a climb or a step stands on a flat ground: {', '.join(SURFACES)}")


def _measure(design, as_json: bool, label: str, one, search, closers=()):
    """one(progress) if it is not None, else search(progress), under a spinner (both return a dict), with
    eq. (3)'s h and the paper's h_trial added (model_h_m, trial_h_m). Printed as JSON (and None returned) with
    `as_json`; a diverged twin is one red line. One run that did not climb exits 1 (after printing): scripts
    can tell. `closers`: the video's, run after whatever happened."""
    from flipwalker.design.climbing import climbing_height

    data = spinning(label, as_json, one if one is not None else search, closers)
    data["model_h_m"] = climbing_height(design)
    data["trial_h_m"] = design.trial.h_trial if design.trial else None
    if as_json:
        echo_json(data)
        _exit_if_failed(one, data)
        if one is None and _found(data) is None:
            raise typer.Exit(1)
        return None
    return data


def _found(data: dict):
    """What a search found: the highest step's or ledge's height, m, or None."""
    return data.get("height_m", data.get("climb_height_m"))


def _video(video, one_run: bool, how: str):
    """The frame hook recording `video` (None without) and its closers; one red line unless this is one run
    (`how`: what to give for one)."""
    if video is not None and not one_run:
        fail(f"--video: record one run at a time: {how}")
    return _frame_hooks(video, False)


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
    seeds: Annotated[int, typer.Option(min=1, max=100, help="with --drop: " + TRIES)] = 1,
    video: VIDEO = None,
    as_json: AS_JSON = False,
) -> None:
    """Measure eq. (3)'s climbing height h in the twin: the trailing segment hangs off a ledge and flips up.

    h: the leading segment's hinge interface centre above the floor, measured on the settled pose.

    The search scans ledges from 0 mm, 10 mm apart, past failures until two in a row fail above a climb,
    then bisects to 0.5 mm above the highest climb, at one seed (`flipwalker sweep climb --seeds N` searches
    per seed); it prints every ledge it tried, and exits 1 with one line where none climbed.
    """
    from flipwalker import experiments
    from flipwalker.sim.terrain import Ledge

    _check_ground(terrain)
    check_mm("drop", drop, Ledge.MAX_DROP, zero_allowed=True)
    if drop is None and seeds > 1:
        fail("--seeds: the search runs at one seed; give --drop MM to count climbs over seeds "
             "(`flipwalker sweep climb --seeds N` searches per seed)")
    hook, closers = _video(video, drop is not None and seeds == 1, "give --drop MM and leave out --seeds")

    def tries(progress):
        """The climb from --drop at --seed, or over --seeds."""
        attempt, _ = experiments.harness.counted(
            lambda s: experiments.run_climb(design, units.from_mm(drop), s, terrain, frame_hook=hook), progress)
        if seeds == 1:
            return attempt(seed).as_dict()
        return {"model": design.name, "segment_length_m": design.segment_length, "drop_m": units.from_mm(drop),
                **over_seeds(attempt, range(seed, seed + seeds), "climbed")}

    one = None if drop is None else tries
    data = _measure(design, as_json, "climbing flips from higher and higher ledges", one,
                    lambda progress: experiments.measured_climbing_height(design, seed, progress=progress,
                                                                          ground=terrain), closers)
    if data is None:
        return
    if "tries" in data:
        heights = [t["climb_height_m"] for t in data["tries"] if t["climb_height_m"] is not None]
        _say(f"FlipWalker {design.name}, ledge {drop:g} mm: {'climbed' if data['climbed'] else 'did not climb'} "
             f"in {of(data['successes'], seeds, 'tries')}, h = "
             + (f"{mm(min(heights))}-{mm(max(heights))} mm" if heights else "—"), data, one)
    elif drop is not None:
        hang = "—" if data["hang_deg"] is None else f"{data['hang_deg']:.1f}"
        _say(f"FlipWalker {design.name}, ledge {drop:g} mm: h = {mm(data['climb_height_m'])} mm, hanging {hang} "
             f"deg: {'climbed' if data['climbed'] else 'did not climb'} ({data['outcome']})", data, one)
    else:
        _found_or_exit(data, "no ledge from 0 mm up was climbed")
        _say(_search_lines(design, data), data)


def _search_lines(design, data: dict) -> str:
    """The climb search's result with the ledge of each height, what h is, and every ledge scanned (the
    search assumes a ledge above one that fails fails too: the scan shows where it does not)."""
    from flipwalker.sim.model import geometry

    def run_at(height_m):
        return next((r for r in data["runs"] if height_m is not None and r["climb_height_m"] == height_m), None)

    def ledge(height_m):
        run = run_at(height_m)
        return "" if run is None else f" from a {mm(run['drop_m'])} mm ledge"

    best = run_at(data["climb_height_m"])
    upright = "" if best is None or best["upright_height_m"] is None else \
        f"; as the segment passed upright the hinge stood at {mm(best['upright_height_m'])} mm"
    half = geometry(design).thickness / 2  # r + R, halved
    return (f"FlipWalker {design.name}: the twin climbs to h = {mm(data['climb_height_m'])} mm"
            f"{ledge(data['climb_height_m'])} and fails at {mm(data['failed_height_m'])} mm"
            f"{ledge(data['failed_height_m'])} ({data['failure']}), {len(data['runs'])} runs\n"
            f"  h: the hinge's interface centre above the floor on the settled pose: the ledge plus half a "
            f"segment's thickness ({mm(half)} mm){upright} (the three readings of h_trial: "
            f"docs/calibration.md)\n"
            + _scan_line("ledges (drop: h)", [(r["drop_m"], f"{mm(r['climb_height_m'])} mm" if r["climbed"]
                                              else "failed") for r in data["scan"]]))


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
    seeds: Annotated[Optional[int], typer.Option(
        min=1, max=100, help="random approaches, seeds from --seed on; default 5 (1 with --video)")] = None,
    video: VIDEO = None,
    as_json: AS_JSON = False,
) -> None:
    """Up a step from the floor by the climb_step maneuver: drive until the wheels stall against the face,
    back off to the start distance that climbs, flip-walk up.

    From random approaches a height counts as climbed where at least 4 of 5 tries climb it (all of fewer);
    the search scans steps from 10 mm, 10 mm apart, past failures until two in a row fail above a climb,
    then bisects to 1 mm above the highest climb; it prints every height it tried (and any it failed below
    the highest), and exits 1 with one line where none climbed.
    With --plain the cycle starts where it is put, and the search tries 0, 40, 80 and 120 mm ahead.
    """
    from flipwalker import experiments
    from flipwalker.experiments import step as steps
    from flipwalker.sim.terrain import Step

    _check_ground(terrain)
    check_mm("height", height, Step.MAX_HEIGHT, zero_allowed=False)
    at = _approach(approach, plain, height)
    h = None if height is None else units.from_mm(height)
    if seeds is None:
        seeds = 1 if video is not None else experiments.harness.SEEDS
    hook, closers = _video(video, h is not None and (plain or at is not None or seeds == 1),
                           "give --height MM, and --seeds 1 or --approach MM")
    if plain:
        one = None if h is None else lambda progress: experiments.run_step(design, h, at, seed, ground=terrain,
                                                                           frame_hook=hook).as_dict()
        search = lambda progress: experiments.highest_step(design, seed, progress=progress, ground=terrain)  # noqa: E731
    else:
        tries = range(seed, seed + seeds)
        one = None if h is None else (
            (lambda progress: steps.step_from_anywhere(design, h, tries, terrain, progress, hook).as_dict())
            if at is None else (lambda progress: experiments.run_step(
                design, h, at, seed, ground=terrain, maneuver=True, frame_hook=hook).as_dict()))
        search = lambda progress: steps.highest_step_from_anywhere(design, tries, ground=terrain,  # noqa: E731
                                                                   progress=progress)
    data = _measure(design, as_json, "climbs higher and higher steps", one, search, closers)
    if data is not None:
        if one is None:
            _found_or_exit(data, "no step from %g mm up was climbed" % units.mm(data["scan"][0]["height_m"]))
        _say(_step_line(design.name, data, height, at), data, one)


def _approach(text, plain: bool, height) -> float | None:
    """--approach in m (None: random), checked against --plain and a search."""
    from flipwalker.experiments.step import APPROACH, FARTHEST

    if text is None or text == "random":
        if plain and text == "random":
            fail("--approach random: the plain cycle starts where it is put; give --approach in mm")
        return APPROACH if plain else None
    try:
        value = float(text)
    except ValueError:
        fail(f"--approach {text!r}: a distance in mm, or 'random'")
    check_mm("approach", value, FARTHEST, zero_allowed=True)
    if height is None and not plain:
        fail("--approach: the maneuver's search draws random approaches; give --height for one approach")
    return units.from_mm(value)


def _step_line(name: str, data: dict, height, at) -> str:
    """The one-line result of `run step`, for a try, the tries at one height, or a search."""
    if "tries" in data:
        n = len(data["seeds"])
        window = data["lower_failures"]
        return (f"FlipWalker {name}: climb_step climbs a {mm(data['height_m'])} mm step from "
                f"{of(data['successes'], n, 'random approaches')} and fails at "
                f"{mm(data['failed_height_m'])} mm, climbed from {of(data['failed_successes'], n)}; "
                f"{sum(len(t['runs']) for t in data['tries'])} runs"
                + (f"; below it, not climbed at {', '.join(mm(h) for h in window)} mm" if window else "") + "\n"
                + _scan_line("steps (climbed from, at 95 %)", [(r["height_m"], of(r["successes"], n, level=""))
                                                                for r in data["scan"]]))
    if "successes" in data:
        where = ", ".join(f"{units.mm(a):.0f}" for a in data["approaches_m"])
        return (f"FlipWalker {name}, step {height:g} mm, climb_step from {where} mm ahead: "
                f"{'climbed' if data['climbed'] else 'did not climb'} "
                f"in {of(data['successes'], len(data['seeds']), 'tries')}")
    if "by_approach" in data:
        tries = ", ".join(f"{units.mm(a):g} mm: {mm(h)}" for a, h in data["by_approach"].items())
        approach_mm = "—" if data["approach_m"] is None else f"{units.mm(data['approach_m']):g}"
        best = [(r["height_m"], "climbed" if r["climbed"] else "failed") for r in data["scan"]
                if r["approach_m"] == data["approach_m"]]
        return (f"FlipWalker {name}: the plain cycle walks onto a {mm(data['height_m'])} mm step from "
                f"{approach_mm} mm ahead and fails at {mm(data['failed_height_m'])} mm ({data['failure']}); "
                f"highest by approach: {tries}; {len(data['runs'])} runs\n"
                + _scan_line(f"steps from {approach_mm} mm ahead", best))
    how = "climb_step" if data["how"] == "climb_step" else "the plain cycle"
    return (f"FlipWalker {name}, step {height:g} mm, {units.mm(at):g} mm ahead, {how}: "
            f"{'climbed' if data['climbed'] else 'did not climb'} in {data['flips_ok']} flips ({data['outcome']})"
            + ("\n" + _timeline(data["phases"]) if data["phases"] else ""))


def _scan_line(what: str, tried: list) -> str:
    """A search's every value, lowest first: '  tried, steps (...): 10 mm 0 of 5 (0-43 %), 20 mm 5 of 5 (57-100 %)'."""
    return f"  tried, {what}: " + ", ".join(f"{mm(x)} mm {outcome}" for x, outcome in tried)


def _found_or_exit(data: dict, why: str) -> None:
    """A search that found nothing: one line saying so, exit 1 (scripts can tell)."""
    if _found(data) is None:
        err.print(f"[bold red]nothing found:[/bold red] {escape(why)}")
        raise typer.Exit(1)


def _timeline(phases: list) -> str:
    """A maneuver's or a script's phases, a line each: start-end s, name, outcome."""
    return "\n".join(f"  {start:5.1f}-{end:5.1f} s  {name}: {outcome}" for name, start, end, outcome in phases)


@run_app.command("gap", cls=Command)
@with_design
def gap(
    design,
    width: Annotated[Optional[float], typer.Option(
        help="gap width in mm; default: the paper's 180, and scans of widths and of placements")] = None,
    mode: Annotated[str, typer.Option(help="flip (the cross_gap maneuver) or drive (the wheels alone)")] = "flip",
    placement: Annotated[float, typer.Option(
        help="mm between the robot's front and the near edge, where the operator puts it (Fig. 5)")] = 20.0,
    approach: Annotated[Optional[float], typer.Option(
        help="start this many mm short instead (up to 400), and tell the maneuver, as an operator reading the "
             "camera would: it drives up to 20 mm short itself")] = None,
    seed: SEED = 0,
    seeds: Annotated[int, typer.Option(min=1, max=100, help=TRIES)] = 1,
    video: VIDEO = None,
    as_json: AS_JSON = False,
) -> None:
    """Cross a gap (Fig. 5) by the cross_gap maneuver: flip a bridge, back up until its legs find the near
    side, flip onto the far side and walk on; or drive, which falls in.

    The robot starts where the paper's operator put it, --placement short of the edge, or --approach short
    and told so (it cannot sense an edge ahead). It crosses where 4 of 5 tries do (all of fewer); otherwise it exits 1 after printing.
    Without --width it also scans widths (100-220 mm) and placements (0-40 mm) at the paper's 180 mm.
    """
    from flipwalker import experiments
    from flipwalker.sim.terrain import Gap

    _check_choice("mode", mode, MODES)
    check_mm("width", width, Gap.MAX_WIDTH, zero_allowed=False)
    check_mm("placement", placement, 0.2, zero_allowed=True)
    check_mm("approach", approach, protocol.MAX_APPROACH_M, zero_allowed=True)
    w, at = None if width is None else units.from_mm(width), units.from_mm(placement)
    told = 0.0 if approach is None else units.from_mm(approach)
    scans = width is None and mode == "flip"
    hook, closers = _video(video, seeds == 1 and not scans, "give --width MM (the paper's: 180) and leave out --seeds")

    def work(progress):
        attempt, _ = experiments.harness.counted(
            lambda s: experiments.run_gap(design, w, s, mode, at, frame_hook=hook, approach=told), progress)
        tried = over_seeds(attempt, range(seed, seed + seeds), "crossed")
        data = {"model": design.name, "segment_length_m": design.segment_length,
                "width_m": tried["tries"][0]["width_m"], "mode": mode, "placement_m": told or at, **tried}
        if scans:
            data["widths"] = experiments.gap_widths(design, seed=seed, progress=progress)
            data["placements"] = experiments.placements(design, seed=seed, progress=progress)
        return data

    data = spinning("crosses gaps", as_json, work, closers)
    if as_json:
        echo_json(data)
    else:
        first = data["tries"][0]
        typer.echo(f"FlipWalker {design.name}, {units.mm(data['width_m']):g} mm gap from {units.mm(data['placement_m']):g} mm "
                   f"short{' (told)' if approach else ''}, {mode}: "
                   f"{'crossed' if data['crossed'] else 'did not cross'} in {of(data['successes'], seeds, 'tries')}; "
                   f"seed {seed}: {first['outcome']} in {first['sim_seconds']:.1f} s")
        typer.echo(_timeline(first["phases"]))
        if scans:
            widths, spots = data["widths"], data["placements"]
            typer.echo("  crosses: " + (", ".join(f"{units.mm(x):g} mm" for x in widths["crossed"]) or "no width") +
                       f" of {len(widths['runs'])} widths tried; at 180 mm from "
                       + (", ".join(f"{units.mm(x):g}" for x in spots["crossed"]) or "no") + " mm short of the edge")
    if not data["crossed"]:
        raise typer.Exit(1)
