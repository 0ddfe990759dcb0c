"""How every command answers bad input: one red line on stderr and exit code 2, never a traceback."""

import typer
from rich.console import Console
from rich.markup import escape
from typer.core import TyperCommand, TyperGroup

err = Console(stderr=True, soft_wrap=True)


def fail(message: str) -> None:
    """One red line on stderr, exit code 2: the CLI's answer to bad input (no traceback)."""
    err.print(f"[bold red]error:[/bold red] {escape(message)}")
    raise typer.Exit(2)


def warn(message: str) -> None:
    """One yellow line on stderr: something the command did not do whole, which does not stop it (a recording
    that a full disk ended early)."""
    err.print(f"[bold yellow]warning:[/bold yellow] {escape(message)}")


def preset(model: str):
    """The Table 1 Design named by --model (S or L, any case), or one line and exit 2."""
    from flipwalker.design.params import PRESETS

    design = PRESETS.get(model.upper())
    if design is None:
        fail(f"--model must be S or L (Table 1), got {model!r}")
    return design


def calibration_profile(spec: str | None):
    """The factors of the profile --calibration names (sim.profile.load; None: none given, the shipped
    default, sim.profile.DEFAULT), or one line and exit 2."""
    from flipwalker.sim.profile import DEFAULT, load

    try:
        return load(DEFAULT if spec is None else spec)
    except ValueError as e:
        fail(f"--calibration: {e}")


class _OneLineErrors:
    """Report click's own usage errors (a number that does not parse, a missing option) as one red line, and
    Ctrl-C as one line and exit code 130 (the shell's for SIGINT); what the command opened it closes on the
    way out (its finally blocks), so nothing finished is lost."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            err.print("[bold red]interrupted[/bold red]")
            raise typer.Exit(130) from None

    def make_context(self, info_name, args, parent=None, **extra):
        try:
            return super().make_context(info_name, args, parent=parent, **extra)
        except Exception as e:  # click's UsageError; Typer >= 0.24 vendors click, so match it by its shape
            if getattr(e, "exit_code", None) != 2 or not hasattr(e, "format_message"):
                raise
            fail(e.format_message().replace("\n", " "))


class Group(_OneLineErrors, TyperGroup):
    """A command group with one-line usage errors."""


class Command(_OneLineErrors, TyperCommand):
    """A command with one-line usage errors."""
