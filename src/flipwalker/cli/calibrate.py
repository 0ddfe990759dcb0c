"""`flipwalker calibrate --to paper|FILE.mcap|FILE`: fit a calibration profile to measurements (flipwalker.calibration)
and write it as JSON, with a plot of each fit target's residual over the trials beside it.

Targets in SI inside; the table shows them in their edge units (mm, BL/s). Errors are one line, exit 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker.cli.console import tables
from flipwalker.cli.errors import Command, fail
from flipwalker.cli.kit import echo_json


def _table(goal, result, title: str) -> None:
    """Each figure the fit counted, then each it held out: goal, the best profile's value, the held-out check's
    (the paper's targets: over drawn robots), the residual in its tolerance, met."""
    from rich.table import Table

    table = Table(title=title)
    for col in ("figure", "role", "goal", "fitted", "checked" if goal.kind == "recording" else "over drawn robots",
                "residual", "tolerance", "met"):
        table.add_column(col, justify="left" if col in ("figure", "role") else "right")
    for name in dict.fromkeys([*result.rows, *result.check]):
        fitted, checked = result.rows.get(name, {}), result.check.get(name, {})
        row = checked or fitted
        residual, outcome = row.get("residual"), row.get("tolerance") == 0
        table.add_row(goal.label(name), row.get("role", ""), goal.shown(name, row.get("goal")),
                      goal.shown(name, fitted.get("measured")), _over_robots(goal, name, checked),
                      "—" if residual is None else (f"{residual:+.2f}" if outcome else f"{residual:+.0%}"),
                      "equal" if outcome else f"{row.get('tolerance', 0):.0%}",
                      "—" if not row else ("yes" if row.get("met") else "no"))
    tables().print(table)


def _over_robots(goal, name: str, checked: dict) -> str:
    """The check's figure: an outcome of the paper's targets as 'k of n (low-high % at 95 %)' over the drawn
    robots that measured it, any other the robots' mean."""
    from flipwalker.experiments.harness import of
    from flipwalker.experiments.targets import TARGET

    values = [v for v in checked.get("values") or () if v is not None]
    if goal.kind == "targets" and TARGET[name].outcome and values:
        return of(sum(v == 1 for v in values), len(values))
    return goal.shown(name, checked.get("mean"))


def _factors(result) -> None:
    from rich.table import Table

    from flipwalker.sim.profile import FACTORS, MECHANISMS

    table = Table(title="Factors on the datasheet twin and mechanisms (spread: within 1 of the best loss)")
    for col in ("factor", "range", "fitted", "spread among the best"):
        table.add_column(col, justify="left" if col == "factor" else "right")
    for f in FACTORS + MECHANISMS:
        lo, hi = result.spread.get(f.name, (None, None))
        value = result.factors.get(f.name)
        table.add_row(f.name, f"{f.low:g}-{f.high:g}", "off" if value is None else f"{value:.3f}",
                      "fixed" if lo is None else f"{lo:.3f}-{hi:.3f}")
    tables().print(table)


def _front(result) -> None:
    """The Pareto front of a multi-objective fit: each profile on it, its loss in each objective."""
    from rich.table import Table

    names = list(result.pareto[0]["objectives"])
    table = Table(title=f"Pareto front: {len(result.pareto)} profiles no other beats in every objective")
    for col in ("trial", *names, "total", *result.free):
        table.add_column(col, justify="right")
    for p in sorted(result.pareto, key=lambda p: p["loss"]):
        table.add_row(str(p["number"]), *(f"{p['objectives'][n]:.3g}" for n in names), f"{p['loss']:.3g}",
                      *(f"{p['factors'][f]:.3f}" for f in result.free))
    tables().print(table)


def plot(goal, result, path: Path) -> None:
    """Each fit figure's residual (in its tolerances) over the trials, and the best loss so far."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    numbers = [t["number"] for t in result.trials]
    for name in goal.fitted():
        scaled = []
        for t in result.trials:
            row = goal.row(name, t["measured"].get(name))
            scaled.append(None if row["residual"] is None or not row["tolerance"] else
                          row["residual"] / row["tolerance"])
        top.plot(numbers, scaled, ".", label=goal.label(name))
    top.axhspan(-1, 1, color="0.9")
    top.set_ylabel("residual / tolerance")
    top.legend(fontsize=7)
    best, lowest = [], float("inf")
    for t in result.trials:
        lowest = min(lowest, t["loss"])
        best.append(lowest)
    bottom.semilogy(numbers, [max(b, 1e-6) for b in best])
    bottom.set_xlabel("trial")
    bottom.set_ylabel("best loss so far")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _goals(to: str, fit: str | None):
    """The goals --to names, steered by the targets --fit declares where it names them (calibration.goals)."""
    from flipwalker import calibration
    from flipwalker.calibration.fit import CalibrationError

    steering = None if fit is None else tuple(f.strip() for f in fit.split(",") if f.strip())
    if steering == ():
        raise CalibrationError("--fit: name at least one target")
    return calibration.goals(to, steering)


def register(app: typer.Typer) -> None:
    app.command("calibrate", cls=Command)(calibrate)


def calibrate(
        to: Annotated[str, typer.Option(metavar="paper|FILE.mcap|FILE", help="what to fit: the paper's measurements; "
                                        "a recording (run --log, serve [--robot URL] --log: its flips' IMU traces, "
                                        "durations and cell current); or a JSON file {\"targets\": {name: SI "
                                        "value}} (names: flipwalker.experiments.targets)")] = "paper",
        trials: Annotated[int, typer.Option(min=1, max=2000, help="profiles to try (a resumed study counts its own)")] = 60,
        workers: Annotated[int, typer.Option(min=1, max=256, help="local processes measuring profiles at once")] = 2,
        scheduler: Annotated[Optional[str], typer.Option(
            help="measure on Dask instead: 'local' or a scheduler's address, tcp://HOST:8786")] = None,
        study: Annotated[Optional[Path], typer.Option(help="keep the study in this journal file: a fit stopped "
                                                      "part-way goes on from it")] = None,
        out: Annotated[Path, typer.Option(help="write the profile here (JSON; `run --calibration FILE`)")] = Path(
            "calibration.json"),
        name: Annotated[str, typer.Option(help="the profile's name, in its JSON")] = "fitted",
        factors: Annotated[Optional[str], typer.Option(help="fit only these, comma-separated (default: all of "
                                                       "sim.profile.FACTORS; a mechanism of sim.profile.MECHANISMS, "
                                                       "e.g. boost_switch_limit_a, only when named); the rest stay "
                                                       "at --base's, a mechanism it does not name off")] = None,
        base: Annotated[str, typer.Option(metavar="NAME|FILE", help="the profile whose factors those not fitted "
                                          "keep: datasheet (every factor 1), a shipped name (paper) or a profile "
                                          "JSON; to add a mechanism to a fit without refitting the rest")] = "datasheet",
        fit: Annotated[Optional[str], typer.Option(
            help="the targets that steer the fit, comma-separated, declared before it: every other is held out "
                 "(default: the role each has in flipwalker.experiments.targets; not with a recording)")] = None,
        seed: Annotated[int, typer.Option(min=0, help="seed of the fit's runs and its sampler")] = 0,
        check_seeds: Annotated[int, typer.Option(min=0, max=100, help="drawn robots the best profile is checked "
                                                 "on afterwards, every target (held-out ones too)")] = 5,
        fit_robots: Annotated[int, typer.Option(min=0, max=20, help="fit the mean over this many drawn robots "
                                                "(seeded after the check's, which stay unseen) instead of the "
                                                "mean robot; 0: the mean robot")] = 0,
        multi: Annotated[bool, typer.Option("--multi", help="one objective per group of figures that conflict (the "
                                            "paper's: climb, speeds, energy; a recording's: motion, current), "
                                            "keeping their Pareto front, instead of one summed loss")] = False,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False) -> None:
    """Fit the twin's calibration factors to measurements (Optuna TPE over the sweep engines) and write the
    profile, a plot of the residuals (FILE.png beside it), and the held-out check."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from flipwalker import calibration
    from flipwalker.calibration.fit import CalibrationError
    from flipwalker.sim.profile import load as load_profile
    from flipwalker.versions import versions

    free = None if factors is None else [f.strip() for f in factors.split(",") if f.strip()]
    try:
        fixed = load_profile(base, any_step=True)  # a starting point: its factors are refitted or kept at this step
    except ValueError as e:
        fail(f"--base: {e}")
    if not out.parent.is_dir():
        fail(f"--out {out}: no folder {out.parent}")
    try:
        goal = _goals(to, fit)
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=Console(stderr=True), disable=as_json, transient=True) as bar:
            task = bar.add_task("calibrating: profiles tried", total=trials + check_seeds)
            result = calibration.fit(goal, free, fixed=fixed, trials=trials, workers=workers, scheduler=scheduler,
                                     study=study, seed=seed, check_seeds=check_seeds, multi=multi, robots=fit_robots,
                                     progress=lambda done, total: bar.update(task, completed=done, total=total))
    except CalibrationError as e:
        fail(str(e))
    except ImportError as e:
        fail(f"flipwalker calibrate needs the [calibrate] extra ({e}); python3 scripts/test.py installs it")
    except KeyboardInterrupt:
        fail("interrupted" + (f": the study in {study} keeps the finished trials; run again to go on" if study
                              else " (give --study FILE to keep the finished trials)"))
    profile = {**result.profile(name, versions()), "base": base}
    try:
        import json

        out.write_text(json.dumps(profile, indent=1) + "\n")
        plot(goal, result, out.with_suffix(".png"))
    except OSError as e:
        fail(f"--out {out}: {e.strerror or e}")
    if as_json:
        echo_json(profile)
        return
    _summary(goal, result, out, base)


def _summary(goal, result, out: Path, base: str) -> None:
    """The fit's tables, its front where it kept one, and one line on the held-out check and what it wrote."""
    first = "datasheet twin" if base == "datasheet" else f"first trial, on {base}"
    _table(goal, result, f"Calibration to {goal.source}: loss {result.loss:.3g} ({first} "
                   f"{result.datasheet_loss if result.datasheet_loss is None else format(result.datasheet_loss, '.3g')})"
                   f", {len(result.trials)} trials")
    _factors(result)
    if result.pareto:
        _front(result)
    held = [k for k, v in result.check.items() if v["role"] == "held-out"]
    missed = [k for k in held if not result.check[k]["met"]]
    typer.echo(f"held out, met: {len(held) - len(missed)} of {len(held)}" + (f" (missed: {', '.join(missed)})"
               if missed else "") + f"; pinned down (spread within 10 %): {', '.join(result.identified) or 'none'}; "
               f"wrote {out} and {out.with_suffix('.png')}")
