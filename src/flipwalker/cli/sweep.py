"""`flipwalker sweep EXPERIMENT --param NAME=SPEC ...`: any experiment over any design field or experiment
option, seeded, on local processes or Dask, resumable, to Parquet (flipwalker.sweeps).

A NAME is an option of `flipwalker design` (cli/designs.FIELDS: leg, offset, servo_torque ..., in their
mm, g, deg), the Design field it sets (leg_length, servo_offset ...) or an option of the experiment. A SPEC
is a list A,B,C, a range START:STOP:STEP (STOP included) or one value (which fixes it). SI inside.
"""

import math
import os
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from flipwalker.cli.kit import echo_json
from flipwalker.cli.designs import FIELDS, OPTION_OF_FIELD, RETIRED
from flipwalker.cli.console import tables
from flipwalker.cli.errors import Command, calibration_profile, err, fail, preset
from flipwalker.cli.experiment import Registered, click_command
from flipwalker.experiments.registry import EXPERIMENTS
from flipwalker.experiments.spec import Axis, Measure
from flipwalker.sweeps.points import MAX_POINTS


def values(name: str, spec: str, kind=float) -> list:
    """The values a SPEC names, in its edge unit; one red line for anything else."""
    if kind is str:
        return spec.split(",")
    try:
        if ":" in spec:
            start, stop, step = (float(p) for p in spec.split(":"))
            if not step > 0 or stop < start or (stop - start) / step >= MAX_POINTS:
                raise ValueError
            out = [start + i * step for i in range(int(math.floor((stop - start) / step + 1e-9)) + 1)]
        else:
            out = [float(p) for p in spec.split(",")]
    except ValueError:
        fail(f"--param {name}={spec}: give START:STOP:STEP (STEP > 0, STOP >= START, at most {MAX_POINTS} "
             "values), A,B,C or one value")
    if not all(math.isfinite(v) for v in out):
        fail(f"--param {name}={spec}: every value must be a finite number")
    if kind is int and any(v != int(v) for v in out):
        fail(f"--param {name}={spec}: {name} takes whole numbers")
    return [kind(v) for v in out]


def resolve(experiment: str, name: str):
    """(the sweep's param name, its figure axis, SI factor, kind, option or None) for a NAME as typed."""
    key = name.strip().replace("-", "_")
    option = EXPERIMENTS[experiment].option_of.get(key)
    if option is not None:
        return key, Axis(option.column, key, option.unit, 1.0 / option.factor), option.factor, option.kind, option
    if key in RETIRED:
        fail(f"--param {name}: {RETIRED[key]}: every row would be the same")
    edge = key if key in FIELDS else OPTION_OF_FIELD.get(key)
    if edge is None:
        fail(f"--param {name}: not a design option ({', '.join(FIELDS)}), a Design field, nor an option of "
             f"{experiment} ({', '.join(EXPERIMENTS[experiment].option_of)})")
    field, factor, unit, _ = FIELDS[edge]
    return field, Axis(field, edge.replace("_", " "), unit, 1.0 / factor), factor, float, None


def parse_params(experiment: str, given: list) -> tuple:
    """({param: [SI values]}, {param: Axis}) from the --param NAME=SPEC texts."""
    params, axes = {}, {}
    for text in given:
        name, eq, spec = text.partition("=")
        if not eq or not name.strip() or not spec.strip():
            fail(f"--param {text!r}: give NAME=SPEC, e.g. leg=130:200:10 or terrain=floor,rocks")
        param, axis, factor, kind, option = resolve(experiment, name)
        if param in params:
            fail(f"--param {name}: given twice (list every value in one SPEC: {name}=A,B,C)")
        edge = values(name, spec.strip(), kind)
        si = edge if kind is str else [kind(v * factor) if kind is int else v * factor for v in edge]
        for typed, v in zip(edge, si):
            why = option.check(v) if option is not None else None
            if why is not None:
                fail(f"--param {name}={typed}: {why}")
        params[param], axes[param] = si, axis
    return params, axes


def _check_plot(plot: Optional[Path], swept: list) -> None:
    """A figure that cannot be written fails before the sweep runs, not after."""
    if plot is None:
        return
    if plot.suffix.lower() != ".png":
        fail(f"--plot {str(plot)!r}: the figure is written as PNG, so the name must end in .png")
    folder = plot.parent
    if not folder.is_dir():
        fail(f"--plot {str(plot)!r}: no folder {str(folder)!r}")
    if not os.access(folder, os.W_OK) or (plot.exists() and not os.access(plot, os.W_OK)):
        fail(f"--plot {str(plot)!r}: cannot write there")
    if not 1 <= len(swept) <= 2:
        fail(f"--plot draws over one or two swept params (those given several values); this sweep sweeps "
             f"{len(swept)}")


def _measure(experiment: str, column: Optional[str]) -> Measure:
    e = EXPERIMENTS[experiment]
    if column is None or column == e.measure.column:
        return e.measure
    numeric = [c for c, t in e.outputs if t != "string"]
    if column not in numeric:
        fail(f"--measure {column!r}: one of {', '.join(numeric)}")
    return Measure(column, column, "")


WHY = 36  # characters of a failure's reason in the summary (the row holds all of it)


def _cell(value, factor=1.0, digits=4) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value * factor:.{digits}g}"


def _summary(title: str, rows: list, swept: list, axes: dict, measure: Measure) -> None:
    """One table row per swept combination: runs, outcomes, the measured quantity over the seeds."""
    from rich.table import Table

    from flipwalker.sweeps.figures import finite, groups

    table = Table(title=title)
    for p in swept:
        table.add_column(f"{axes[p].label} ({axes[p].unit})" if axes[p].unit else axes[p].label, justify="right",
                         no_wrap=True)
    unit = f" ({measure.unit})" if measure.unit else ""
    spread = len({r["seed"] for r in rows}) > 1
    for col in ("runs", "done", f"{measure.label}{unit}") + (("min-max",) if spread else ()):
        table.add_column(col, justify="right", no_wrap=True)
    if measure.prediction is not None:
        table.add_column(f"design model{unit}", justify="right", no_wrap=True)
    table.add_column("invalid / first failure", min_width=12)
    for key, at in groups(rows, [axes[p].column for p in swept]).items():
        got = finite(r[measure.column] for r in at if r["status"] == "ok")
        first = next((r["reason"] or r["outcome"] for r in at if r["status"] != "ok" or r["outcome"] != "done"), "")
        cells = [v if isinstance(v, str) else _cell(v, axes[p].factor) for p, v in zip(swept, key)]
        cells += [str(len(at)), str(sum(r["outcome"] == "done" for r in at)),
                  _cell(sum(got) / len(got) if got else None, measure.factor)]
        if spread:
            cells.append(f"{_cell(min(got), measure.factor, 3)}-{_cell(max(got), measure.factor, 3)}" if got else "—")
        if measure.prediction is not None:
            cells.append(_cell(at[0][measure.prediction], measure.factor))
        table.add_row(*cells, first if len(first) <= WHY else first[:WHY - 1] + "…")
    tables().print(table)


def _json_safe(row: dict) -> dict:
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in row.items()}


def sweep_command(experiment: str):
    """The `flipwalker sweep EXPERIMENT` command."""
    e = EXPERIMENTS[experiment]

    def command(
        param: Annotated[Optional[List[str]], typer.Option(
            help="NAME=SPEC: a design option (leg, offset, servo_torque, mass ... in mm, g, deg as `flipwalker "
                 "design`) or an option of this experiment; SPEC A,B,C or START:STOP:STEP; repeat for more")] = None,
        model: Annotated[str, typer.Option(help="S or L (Table 1): the design the params vary")] = "L",
        seeds: Annotated[int, typer.Option(min=1, max=10000, help="seeded runs of every design point")] = 1,
        seed: Annotated[int, typer.Option(min=0, max=2**31, help="the first seed (then seed+1, ...)")] = 0,
        out: Annotated[Optional[Path], typer.Option(
            help="keep the rows in this folder of Parquet files (e.g. results.parquet; pyarrow and pandas read "
                 "it as one table); rerunning into it runs only the missing points")] = None,
        workers: Annotated[Optional[int], typer.Option(min=1, max=256,
                                                       help="local worker processes (default: the CPUs)")] = None,
        scheduler: Annotated[Optional[str], typer.Option(
            help="run on Dask: 'local' (a LocalCluster for this sweep) or a scheduler's address, tcp://HOST:8786")]
        = None,
        plot: Annotated[Optional[Path], typer.Option(help="draw the measured quantity over the swept params "
                                                          "(one or two) to this PNG")] = None,
        measure: Annotated[Optional[str], typer.Option(
            help=f"the output the summary and figure show (default {e.measure.column})")] = None,
        spread: Annotated[bool, typer.Option("--spread", help="each seed draws its robot from the ranges of "
                                             "docs/calibration.md (default: the mean robot on every seed)")] = False,
        calibration: Annotated[Optional[str], typer.Option(
            metavar="FILE|NAME", help="the mean robot of this calibration profile (default: paper; datasheet: today's twin)")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object: every row")] = False,
    ) -> None:
        import tempfile

        from flipwalker import sweeps

        base = preset(model)
        params, axes = parse_params(experiment, param or [])
        what = _measure(experiment, measure)
        profile = calibration_profile(calibration)
        try:
            spec = sweeps.Sweep(experiment, base, params, tuple(range(seed, seed + seeds)), spread, profile)
        except ValueError as error:
            fail(str(error))
        _check_plot(plot, spec.swept())
        if scheduler is not None and scheduler != "local" and workers is not None:
            fail(f"--workers sets local processes; the cluster at {scheduler} has its own workers")
        with tempfile.TemporaryDirectory(prefix="flipwalker-sweep-") as scratch:
            folder = out if out is not None else Path(scratch) / "rows"
            result = _run(spec, folder, workers, scheduler, as_json, out)
        swept = spec.swept()
        rows = result.rows
        if as_json:
            echo_json({"experiment": experiment, "model": base.name, "out": None if out is None else str(out),
                       "ran": result.ran, "kept": result.kept, "lost": len(result.lost), "damaged": result.damaged,
                       "rows": [_json_safe(r) for r in rows]})
        else:
            _summary(f"{experiment}, FlipWalker {base.name}: {len(rows)} runs", rows, swept, axes, what)
            counts = ", ".join(f"{sum(r['status'] == s for r in rows)} {s}" for s in sweeps.catalog.STATUSES)
            kept = "" if out is None else f", {result.kept} already in {out}"
            typer.echo(f"{result.ran} ran now{kept}: {counts}")
            if result.damaged:
                typer.echo(f"{result.damaged} rows in {out} did not read back: set aside in "
                           f"{out / sweeps.store.DAMAGED} and run again")
        if plot is not None and rows:
            _draw(plot, rows, what, [axes[s] for s in swept], f"FlipWalker {base.name}, {experiment}: {what.label}",
                  as_json)
        if result.lost:
            err.print(f"[bold red]error:[/bold red] {len(result.lost)} points lost their worker "
                      f"{sweeps.engines.MAX_DEATHS} times each: run the same command again to retry them")
            raise typer.Exit(1)
        if rows and all(r["status"] == "invalid" for r in rows):
            fail(f"every one of the {len(rows)} points is an invalid design, so nothing ran "
                 f"(first: {rows[0]['reason']})")

    command.__doc__ = (f"Sweep `{experiment}`: {e.help}, over the product of the --param values times "
                       f"--seeds, one Parquet row per run. Options of {experiment}: " +
                       "; ".join(f"{o.name} ({o.unit + ', ' if o.unit else ''}default "
                                 f"{_default(o)}): {o.help}" for o in e.options) + ".")
    return command


def _draw(plot: Path, rows: list, what, axes: list, title: str, quiet: bool) -> None:
    """The measured quantity over the one or two swept params' `axes`, to the PNG `plot`."""
    from flipwalker.sweeps.figures import draw

    try:
        draw(plot, rows, what, axes[0], axes[1] if len(axes) > 1 else None, title)
    except OSError as error:
        fail(f"--plot {str(plot)!r}: cannot write: {error.strerror or error}")
    if not quiet:
        typer.echo(f"wrote {plot}")


def _default(option) -> str:
    if option.kind is str:
        return f"{option.default}, of {' '.join(option.choices)}"
    return "none" if option.default is None else f"{option.default / option.factor:g}"


def _run(spec, folder: Path, workers, scheduler, quiet: bool, out):
    """sweeps.run under a progress bar with rate and ETA; one red line for a folder or scheduler it cannot
    use, and for Ctrl-C (the finished rows stay in `out`)."""
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)
    from rich.text import Text

    from flipwalker import sweeps

    class Rate(ProgressColumn):
        def render(self, task):
            return Text("—" if task.speed is None else f"{task.speed:.2f} runs/s")

    started = []
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), Rate(), TextColumn("ETA"),
                  TimeRemainingColumn(), TimeElapsedColumn(), console=Console(stderr=True), disable=quiet,
                  transient=True) as bar:
        task = bar.add_task(f"{spec.experiment} points", total=spec.size)

        def progress(done, total):
            if not started:  # the rows already there: the rate and ETA count this run's points only
                bar.reset(task, total=total, completed=done)
                started.append(done)
            bar.update(task, completed=done, total=total)

        try:
            return sweeps.run(spec, folder, workers, scheduler, progress=progress)
        except (sweeps.StoreError, sweeps.EngineError) as error:
            fail(str(error))
        except KeyboardInterrupt:
            bar.stop()
            kept = f"the finished rows are in {out}: run the same command again to run the rest" if out is not None \
                else "nothing kept (give --out to keep the finished rows)"
            err.print(f"[bold red]interrupted:[/bold red] {kept}")
            raise typer.Exit(130) from None


class Sweeps(Registered):
    """The `sweep` group: one command per registered experiment, made when asked for."""

    build = staticmethod(lambda experiment: click_command(experiment.name, sweep_command(experiment.name)))


def register(app: typer.Typer) -> None:
    """Add `sweep` to the root app."""
    sweep_app = typer.Typer(cls=Sweeps, no_args_is_help=True,
                            help="Sweeps of the twin: any experiment over any design field or option, seeded, on "
                                 "local processes or Dask, one Parquet row per run.")
    app.add_typer(sweep_app, name="sweep")
    sweep_app.command("flat", cls=Command, hidden=True)(sweep_command("walk"))  # as `flipwalker run flat`
