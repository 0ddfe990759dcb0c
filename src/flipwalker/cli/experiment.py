"""`flipwalker run NAME` for every registered experiment (experiments.registry) that has no command of its
own: its options as `--NAME` in their edge units, the design options of `flipwalker design`, `--seed`,
`--seeds` and `--json`. The `run` and `sweep` groups (`Registered`) list and build their experiments' commands
when asked, so an experiment registered by a plugin or a test shows up without a line of CLI code.
"""

from __future__ import annotations

import inspect
from typing import Annotated, Optional

import typer

from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, Group, fail
from flipwalker.cli.kit import echo_json
from flipwalker.cli.lengths import SMALLEST, plausible
from flipwalker.experiments.spec import Refused

KEYWORD = inspect.Parameter.KEYWORD_ONLY


def _edge(option, value):
    """An SI value as typed at the edge (mm for a length)."""
    return value if value is None or option.kind is str or option.factor == 1.0 else value / option.factor


def _si(option, typed):
    """A value typed at the edge, in SI; one red line where the option does not allow it."""
    if typed is None:
        return None
    if option.unit == "mm" and option.name in SMALLEST:
        plausible(option.name, typed)  # 0.3 mm meant as 0.3 m is one line, not a run
    value = typed if option.kind is str else typed * option.factor
    value = int(round(value)) if option.kind is int else value
    why = option.check(value)
    if why is not None:
        fail(f"--{option.name.replace('_', '-')} {typed}: {why}")
    return value


def _parameter(option):
    kind = option.kind if option.kind is str or option.factor == 1.0 else float
    text = option.help + (f", {option.unit}" if option.unit else "")
    if option.choices:
        text += f" ({', '.join(option.choices)})"
    return inspect.Parameter(option.name, KEYWORD, default=_edge(option, option.default),
                             annotation=Annotated[Optional[kind], typer.Option(help=text)])


def click_command(name: str, function):
    """`function` as the click command `name` (with one-line usage errors), outside any group."""
    app = typer.Typer()
    app.command(name, cls=Command)(function)
    return typer.main.get_command(app)


def command(experiment):
    """A click command that runs `experiment` over seeds and prints each run's line (or the rows as JSON)."""

    def run(design, seed, seeds, as_json, **typed):
        from flipwalker.cli.run import spinning

        options = {o.column: _si(o, typed[o.name]) for o in experiment.options}

        def work(progress):
            results = []
            for s in range(seed, seed + seeds):
                results.append((s, experiment.run(design, options, s)))
                progress(len(results), None)
            return results

        try:
            results = spinning(f"{experiment.name}, {design.name}", as_json, work)
        except Refused as e:
            fail(str(e))
        if as_json:
            echo_json({"experiment": experiment.name, "model": design.name, "options": options,
                       "runs": [{"seed": s, **r.as_row()} for s, r in results]})
            return
        for s, r in results:
            typer.echo(f"{experiment.name}, {design.name}, seed {s}: {r.line()}")

    own = [_parameter(o) for o in experiment.options] + [
        inspect.Parameter("seed", KEYWORD, default=0, annotation=Annotated[int, typer.Option(
            min=0, help="the first seed")]),
        inspect.Parameter("seeds", KEYWORD, default=1, annotation=Annotated[int, typer.Option(
            min=1, max=100, help="run this many seeds from --seed")]),
        inspect.Parameter("as_json", KEYWORD, default=False, annotation=Annotated[bool, typer.Option(
            "--json", help="print one JSON object: every run's row")])]

    run.__signature__ = inspect.Signature([inspect.Parameter("design", KEYWORD)] + own)
    run.__annotations__ = {p.name: p.annotation for p in own}
    run.__doc__ = f"{experiment.help[:1].upper()}{experiment.help[1:]} (the registered experiment " \
                  f"{experiment.name!r}); prints its measure per seed."
    return click_command(experiment.name, with_design(run))


class Registered(Group):
    """A group's own commands, then one per registered experiment that has none, made by `build(experiment)`
    when asked for (so an experiment registered after the CLI was built shows up too)."""

    build = None

    def list_commands(self, ctx):
        from flipwalker.experiments.registry import EXPERIMENTS

        names = super().list_commands(ctx)
        return names + [n for n in EXPERIMENTS if n not in names]

    def get_command(self, ctx, name):
        from flipwalker.experiments.registry import EXPERIMENTS

        found = super().get_command(ctx, name)
        if found is None and name in EXPERIMENTS:
            return type(self).build(EXPERIMENTS[name])
        return found


class Experiments(Registered):
    """The `run` group: a generated command for each experiment that has no hand-written one."""

    build = staticmethod(command)
