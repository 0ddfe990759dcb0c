"""Floor 6: the `flipwalker` command line. Each area registers its own commands from its own module."""

import typer

from flipwalker.cli import calibrate, coop, design, errors, firmware, model, report, run, serve, sitl, sweep, terrain

app = typer.Typer(
    name="flipwalker",
    help="FlipWalker: design model, MuJoCo digital twin, gait and control stack (IROS 2025 robot). "
    "Lengths are in millimetres and angles in degrees at this edge; SI inside.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
for area in (design, model, run, terrain, coop, serve, firmware, sitl, report, sweep, calibrate):
    area.register(app)


@app.command()
def version() -> None:
    """Print the flipwalker version."""
    from flipwalker import __version__

    typer.echo(__version__)


def main() -> None:
    """Entry point of the `flipwalker` script: a plugin experiment that did not load is one line, exit 2."""
    from flipwalker.experiments.registry import BROKEN

    if BROKEN:
        errors.err.print("[bold red]error:[/bold red] " + "; ".join(BROKEN), highlight=False)
        raise SystemExit(2)
    app()
