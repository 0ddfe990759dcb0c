"""`flipwalker report`: the paper's numbers beside ours (flipwalker.report), as Markdown or one JSON object.

Errors are one line on stderr with exit code 2.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker.cli.errors import Command, fail


def _progress_bar(disable: bool):
    """A rich progress bar on stderr, one task per twin run; returns (bar, progress(label, done, total))."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed:.4g}"),
                   TimeElapsedColumn(), console=Console(stderr=True), disable=disable, transient=True)
    tasks = {}

    def progress(label, done, total):
        if label not in tasks:
            tasks[label] = bar.add_task(label, total=total)
        bar.update(tasks[label], completed=done, total=total)

    return bar, progress


def register(app: typer.Typer) -> None:
    """Add `report` to the root app."""

    @app.command("report", cls=Command)
    def report(
        out: Annotated[Optional[Path], typer.Option(help="write the Markdown here (e.g. docs/reproduction.md)")] = None,
        quick: Annotated[bool, typer.Option("--quick", help="0.5 m twin runs instead of the paper's 2.5 m")] = False,
        seed: Annotated[int, typer.Option(min=0, help="seed of the twin's sensor noise and biases")] = 0,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead of Markdown")] = False,
    ) -> None:
        """Regenerate every number of the paper this project can compute, beside the paper's value.

        Table 1, Section III-B, Section IV-C, Table 2, and what the twin cannot reproduce yet.
        """
        from flipwalker import report as rep
        from flipwalker.sim import SimulationError

        if out is not None and out.suffix.lower() != ".md":
            fail(f"--out {str(out)!r}: the report is Markdown, so the name must end in .md")
        if out is not None and not out.parent.is_dir():
            fail(f"--out {str(out)!r}: no folder {str(out.parent)!r}")
        bar, progress = _progress_bar(disable=as_json)
        try:
            with bar:
                data = rep.reproduce(quick=quick, seed=seed, progress=progress)
        except SimulationError as e:
            fail(f"twin run failed: {e}")
        text = rep.markdown(data)
        if out is not None:
            try:
                out.write_text(text + "\n")
            except OSError as e:
                fail(f"--out {str(out)!r}: cannot write: {e.strerror or e}")
        if as_json:
            typer.echo(json.dumps(data))
        elif out is None:
            typer.echo(text)
        else:
            typer.echo(f"wrote {out}")
