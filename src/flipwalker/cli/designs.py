"""The design options every command that builds a robot takes: `--model` plus one option per Design field.

`flipwalker design`, `flipwalker run flat|climb|step|cot` all say the same `--segment 250 --leg 165
--offset 25 --servo-torque 2.06 ...` (millimetres, degrees, grams at this edge; SI in the Design), so a
variant is built, validated and named one way everywhere. `@with_design` adds the options to a Typer
command and hands it the Design it describes as `design`.
"""

from __future__ import annotations

import functools
import inspect
import math
import re
import typing
from typing import Annotated, Optional

import typer

from flipwalker.cli.errors import fail, preset, warn
from flipwalker.cli.lengths import SMALLEST, plausible
from flipwalker.units import DEG, G, G_PER_KG, MM, MM_PER_M

# option -> (Design field, factor from the edge unit to SI, edge unit, what it is)
FIELDS = {
    "segment": ("segment_length", MM, "mm", "one segment's length, end to end (1 BL)"),
    "width": ("width", MM, "mm", "robot width"),
    "stacked_height": ("height", MM, "mm", "robot height, two segments stacked (Table 1)"),
    "mass": ("mass", G, "g", "total mass of both segments"),
    "inner_radius": ("r", MM, "mm", "r, inner radius of the end"),
    "outer_radius": ("R", MM, "mm", "R, outer radius of the end"),
    "leg": ("leg_length", MM, "mm", "L, leg length from the servo axis to the tip"),
    "offset": ("servo_offset", MM, "mm", "d, servo offset from the interface centre A"),
    "rom": ("servo_rom", DEG, "deg", "servo range of motion; theta_max = rom / 2"),
    "servo_torque": ("servo_stall_torque", 1.0, "N m", "servo stall torque tau_m"),
    "servo_speed": ("servo_no_load_speed", DEG, "deg/s", "servo no-load speed"),
    "tip_radius": ("leg_tip_radius", MM, "mm", "leg-tip radius"),
    "wheel_radius": ("wheel_radius", MM, "mm", "wheel radius"),
    "wheel_track": ("wheel_track", MM, "mm", "distance between the wheels"),
    "battery_capacity": ("battery_capacity", 3.6, "mA h", "battery capacity"),
    "idle_power": ("idle_power", 1.0, "W", "idle electrical draw"),
}
OPTION_OF_FIELD = {spec[0]: name for name, spec in FIELDS.items()}
# options still taken for one release, each ignored with its reason (CHANGELOG: what replaced it)
RETIRED = {"battery_voltage": "no model reads it: the twin's cell is the paper's one 18650 (sim/power.py's "
                              "discharge curve), whatever a design says"}


_SI_TO_EDGE = ((re.compile(r"(-?\d+(?:\.\d+)?(?:e-?\d+)?) m\b"), MM_PER_M, "mm"),
               (re.compile(r"(-?\d+(?:\.\d+)?(?:e-?\d+)?) kg\b"), G_PER_KG, "g"))


def edge_units(text: str) -> str:
    """`text` with its SI lengths and masses in the CLI's millimetres and grams."""
    for pattern, factor, unit in _SI_TO_EDGE:
        text = pattern.sub(lambda m: f"{float(m.group(1)) * factor:.6g} {unit}", text)
    return text


def design_error(e, given: dict) -> str:
    """A DesignError in the user's terms: the option they typed (of the fields the check reads), its value as
    typed, and what is allowed in millimetres and grams."""
    names = [OPTION_OF_FIELD[f] for f in (e.field, *e.involves) if f in OPTION_OF_FIELD]
    if not names:
        return edge_units(str(e))
    name = next((n for n in names if n in given), names[0])
    typed = f" {given[name]:g} {FIELDS[name][2]}" if name in given else ""
    return f"--{name.replace('_', '-')}{typed}: allowed {edge_units(e.allowed)}"


def build(model: str, given: dict):
    """The preset `model` with the options in `given` (edge units) applied, or one red line and exit 2."""
    from flipwalker.design.params import DesignError

    base = preset(model)
    for name, value in given.items():
        if name in SMALLEST:
            plausible(name, value)
    changes = {FIELDS[k][0]: v * FIELDS[k][1] for k, v in given.items()}
    changes = {f: v for f, v in changes.items() if not math.isclose(v, getattr(base, f), rel_tol=1e-9)}
    if not changes:
        return base
    try:
        return base.with_(name=f"custom (from {base.name})", trial=None, **changes)
    except DesignError as e:
        fail(design_error(e, given))


def _options(taken) -> list[inspect.Parameter]:
    model = inspect.Parameter("model", inspect.Parameter.KEYWORD_ONLY, default="L",
                              annotation=Annotated[str, typer.Option(help="preset to start from: S or L (Table 1)")])
    return [model] + [
        inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=None, annotation=Annotated[
            Optional[float], typer.Option(help=f"{what}, in {unit} (default: the preset's)", show_default=False,
                                          rich_help_panel="Design (default: the preset's)")])
        for name, (_, _, unit, what) in FIELDS.items() if name not in taken] + [
        inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=None,
                          annotation=Annotated[Optional[float], typer.Option(hidden=True)])
        for name in RETIRED if name not in taken]


def with_design(command):
    """Give a Typer command `--model` and the FIELDS options; it receives the Design as `design` (and the
    options as typed, in edge units, as `design_options` if it asks for them). An option the command
    names itself is the command's (`run step --height` is the step's; the robot's height is not the twin's)."""
    signature = inspect.signature(command)
    hints = typing.get_type_hints(command, include_extras=True)  # the command's module may defer annotations
    own = [p.replace(annotation=hints.get(p.name, p.annotation)) for p in signature.parameters.values()
           if p.name not in ("design", "design_options")]
    taken = {p.name for p in own}

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        given = {k: kwargs.pop(k) for k in list(FIELDS) if k in kwargs and k not in taken}
        given = {k: v for k, v in given.items() if v is not None}
        for name in RETIRED:
            if kwargs.pop(name, None) is not None:
                warn(f"--{name.replace('_', '-')} is ignored and goes in the next release: {RETIRED[name]}")
        design = build(kwargs.pop("model"), given)
        if "design_options" in signature.parameters:
            kwargs["design_options"] = given
        return command(*args, design=design, **kwargs)

    wrapper.__signature__ = signature.replace(parameters=own + _options(taken), return_annotation=None)
    wrapper.__annotations__ = {p.name: p.annotation for p in wrapper.__signature__.parameters.values()}
    return wrapper
