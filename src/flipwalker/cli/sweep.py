"""`flipwalker sweep climb`: the twin's climbing height over a (d, L) grid beside eq. (3) (flipwalker.sweeps).

Millimetres at this edge; SI inside. A range is START:STOP:STEP (STOP included), a list A,B,C, or one value.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker import paper, protocol
from flipwalker.cli.run import mm
from flipwalker.cli.errors import Command, Group, fail, preset

MAX_POINTS = 400


def values_mm(option: str, text: str) -> list[float]:
    """The metres a range or list in mm names; one red line for anything else."""
    try:
        if ":" in text:
            start, stop, step = (float(p) for p in text.split(":"))
            if not step > 0 or stop < start:
                raise ValueError
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            mm = [start + i * step for i in range(n)]
        else:
            mm = [float(p) for p in text.split(",")]
    except ValueError:
        fail(f"--{option} {text!r}: give START:STOP:STEP (STEP > 0, STOP >= START), A,B,C or one value, in mm")
    if not all(math.isfinite(v) and v > 0 for v in mm) or len(mm) > MAX_POINTS:
        fail(f"--{option} {text!r}: every value must be a positive length in mm, at most {MAX_POINTS} of them")
    return [v / 1000.0 for v in mm]


def _figure(path: Path, rows: list, base_name: str) -> None:
    """Twin h and eq. (3)'s h against L, one colour per d."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    offsets = sorted({r["servo_offset_m"] for r in rows})
    for i, d in enumerate(offsets):
        mine = [r for r in rows if r["servo_offset_m"] == d and r["error"] is None]
        legs = [1e3 * r["leg_length_m"] for r in mine]
        color = plt.cm.viridis(i / max(1, len(offsets) - 1))
        ax.plot(legs, [1e3 * r["model_h_m"] for r in mine], "--", color=color, label=f"eq. (3), d = {1e3 * d:g} mm")
        twin = [(leg, 1e3 * r["twin_h_m"]) for leg, r in zip(legs, mine) if r["twin_h_m"] is not None]
        ax.plot([p[0] for p in twin], [p[1] for p in twin], "o-", color=color, label=f"twin, d = {1e3 * d:g} mm")
    ax.set_xlabel("leg length L (mm)")
    ax.set_ylabel("climbing height h (mm)")
    ax.set_title(f"FlipWalker {base_name}: the twin's climbing flip against eq. (3)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def register(app: typer.Typer) -> None:
    """Add `sweep` to the root app."""
    sweep_app = typer.Typer(cls=Group, no_args_is_help=True,
                            help="Sweeps of the twin over a design space, spread over worker processes.")
    app.add_typer(sweep_app, name="sweep")

    @sweep_app.command("climb", cls=Command)
    def climb(
        model: Annotated[str, typer.Option(help="S or L (Table 1): the design the grid varies")] = "L",
        offset: Annotated[str, typer.Option(help="servo offsets d, in mm (range or list)")] = f"{paper.TABLE_1['L']['d'].value:g}",
        leg: Annotated[str, typer.Option(help="leg lengths L, in mm (range or list)")] = "130:200:10",
        workers: Annotated[Optional[int], typer.Option(min=1, max=256,
                                                       help="worker processes (default: the CPUs)")] = None,
        seed: Annotated[int, typer.Option(help="seed of sensor noise and biases")] = 0,
        plot: Annotated[Optional[Path], typer.Option(help="also write the curves to this PNG")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    ) -> None:
        """Measure the twin's climbing height (as `run climb` does, 2 mm resolution) at every (d, L) of a
        grid around Model S or L, beside eq. (3)'s h: Fig. 3(b)'s surface, checked by physics."""
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        from flipwalker.sim import SimulationError
        from flipwalker.sweeps import climb_sweep

        base = preset(model)
        offsets, legs = values_mm("offset", offset), values_mm("leg", leg)
        if len(offsets) * len(legs) > MAX_POINTS:
            fail(f"{len(offsets)} x {len(legs)} points: at most {MAX_POINTS} in one sweep")
        if plot is not None and plot.suffix.lower() != ".png":
            fail(f"--plot {str(plot)!r}: the figure is written as PNG, so the name must end in .png")
        with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                      TimeElapsedColumn(), disable=as_json, transient=True) as bar:
            task = bar.add_task("design points", total=len(offsets) * len(legs))
            try:
                rows = climb_sweep(base, offsets, legs, seed, workers,
                                   progress=lambda done, total: bar.update(task, completed=done))
            except SimulationError as e:
                fail(str(e))
        if plot is not None:
            try:
                _figure(plot, rows, base.name)
            except OSError as e:
                fail(f"--plot {str(plot)!r}: cannot write: {e.strerror or e}")
        if as_json:
            typer.echo(json.dumps({"model": base.name, "seed": seed, "points": rows}))
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"Climbing height h over (d, L), FlipWalker {base.name} (mm)")
        for col in ("d", "L", "eq. (3)", "twin", "twin - eq. (3)", "why the next ledge fails"):
            table.add_column(col, justify="right")
        for r in rows:
            if r["error"] is not None:
                table.add_row(mm(r["servo_offset_m"]), mm(r["leg_length_m"]), "—", "—", "—", r["error"])
                continue
            diff = "—" if r["twin_h_m"] is None else f"{1e3 * (r['twin_h_m'] - r['model_h_m']):+.1f}"
            table.add_row(mm(r["servo_offset_m"]), mm(r["leg_length_m"]), mm(r["model_h_m"]), mm(r["twin_h_m"]),
                          diff, protocol.failure_reason(r["failure"] or "no failure"))
        Console().print(table)
        if plot is not None:
            typer.echo(f"wrote {plot}")
