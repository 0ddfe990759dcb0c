"""`flipwalker design`: the Section III design report, the Fig. 3(b) surface and the inverse question.

Millimetres, degrees and grams at this edge; the design model inside works in SI.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from flipwalker.cli.console import tables
from flipwalker.cli.kit import echo_json
from flipwalker.cli.designs import design_error, edge_units, with_design
from flipwalker.cli.errors import Command, Group, fail
from flipwalker.cli.lengths import plausible
from flipwalker.design.params import DesignError
from flipwalker.units import MM

app = typer.Typer(cls=Group, invoke_without_command=True, no_args_is_help=False,
                  help="The paper's design model (Section III): climbing height, flip torque, time, CoT.")


@app.callback()
@with_design
def report(
    ctx: typer.Context,
    design,
    design_options,
    damping: Annotated[float, typer.Option(help="viscous loss of the flip ODE, in N m s/rad")] = 0.0,
    restitution: Annotated[float, typer.Option(help="restitution at landing, 0 <= e < 1")] = 0.0,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead of tables")] = False,
) -> None:
    """Print the design report of a preset (Table 1), with any field overridden (mm, deg, g at this edge)."""
    ctx.obj = design
    if ctx.invoked_subcommand is not None:
        return
    from flipwalker.design.report import design_report

    try:
        data = design_report(design, damping=damping, restitution=restitution)
    except DesignError as e:
        fail(design_error(e, design_options))
    if as_json:
        echo_json(data)
    else:
        print_report(data)


def print_report(r: dict) -> None:
    """The report as rich tables."""
    out = tables(soft_wrap=True)
    name = r["model"] if r["model"].startswith("custom") else f"Model {r['model']}"
    t = Table(title=f"FlipWalker {name}: climbing (eq. 3, theta_max {r['theta_max_deg']:g} deg, "
                    f"gamma_c {r['climbing_gamma_deg']:g} deg)")
    t.add_column("quantity"), t.add_column("value", justify="right")
    t.add_row("leg L / offset d", f"{r['leg_mm']:g} / {r['offset_mm']:g} mm")
    t.add_row("predicted climbing height h", f"{r['climbing_height_mm']:.2f} mm")
    if r["h_trial_mm"] is not None:
        t.add_row("measured h_trial (Table 1)", f"{r['h_trial_mm']:.2f} mm")
        t.add_row("trial - model", f"{r['difference_mm']:+.2f} mm")
        t.add_row("leg-contact angle phi: model / implied by trial",
                  f"{r['contact_angle_deg']:.1f} / {r['implied_contact_angle_deg']:.1f} deg")
    out.print(t)
    if r["explanation"]:
        out.print(f"  why: {r['explanation']}")
    f = Table(title="Flip (Section III-B)")
    f.add_column("quantity"), f.add_column("value", justify="right")
    f.add_row("gamma at leg cut-off (coupling)", f"{r['gamma_deg']:.2f} deg")
    f.add_row("COM distance r, inertia I", f"{r['com_distance_mm']:g} mm / {r['inertia_kg_m2']:.3e} kg m^2")
    f.add_row("min torque, paper's work condition", f"{r['min_flip_torque_nm']:.4f} N m")
    f.add_row("servo margin over it", f"{r['torque_margin']:.2f} x")
    f.add_row("min torque to lift off from rest (E6)", f"{r['lift_off_torque_nm']:.4f} N m")
    f.add_row("servo margin over it", f"{r['lift_off_margin']:.2f} x")
    for key, label in (("flip_ideal", "stall torque"), ("flip_servo", "servo curve")):
        s = r[key]
        value = (f"{s['flip_time_s']:.3f} s, {s['omega_vertical_rad_s']:.2f} rad/s at vertical"
                 if s["made_it"] else f"fails: {s['reason']}")
        f.add_row(f"flip time, {label}", value)
    if r["flip_walk_bound_bl_s"] is not None:
        f.add_row("flip-walk speed bound (paper: 0.2)",
                  f"{r['flip_walk_bound_bl_s']:.2f} BL/s")
    out.print(f)
    if r["cost_of_transport"]:
        c = Table(title="Cost of transport, eq. (17): the paper's measurement as a prediction")
        for col in ("mode", "CoT", "distance", "time", "energy", "mean power", "of it idle"):
            c.add_column(col, justify="right")
        for p in r["cost_of_transport"]:
            c.add_row(p["mode"], f"{p['cot']:g}", f"{p['distance_m']:g} m", f"{p['duration_s']:.1f} s",
                      f"{p['energy_j']:.1f} J", f"{p['mean_power_w']:.2f} W",
                      f"{p['idle_energy_j']:.1f} J")
        out.print(c)


@app.command(cls=Command)
def surface(
    ctx: typer.Context,
    out_path: Annotated[Path, typer.Option("--out", help="PNG file to write")] = Path("fig3b_surface.png"),
) -> None:
    """Write Fig. 3(b): the (d, L) climbing-height surface with Models S, L (and a custom design) marked."""
    from flipwalker.design.report import surface_figure

    if out_path.suffix.lower() != ".png":
        fail(f"--out {str(out_path)!r}: the figure is written as PNG, so the name must end in .png")
    try:
        surface_figure(out_path, ctx.obj)
    except OSError as e:
        fail(f"--out {str(out_path)!r}: cannot write: {e.strerror or e}")
    tables(soft_wrap=True).print(f"wrote {out_path}")


@app.command("solve", cls=Command)
def solve_cmd(
    ctx: typer.Context,
    height: Annotated[float, typer.Option(help="target climbing height, in mm")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Which (d, L) reach a target climbing height? The shortest leg for the design's d, and over the grid."""
    from flipwalker.design.report import solve_report

    plausible("height", height)
    try:
        data = solve_report(ctx.obj, height * MM)
    except DesignError as e:
        fail(f"--height {height:g} mm: allowed {edge_units(e.allowed)}" if e.field == "height"
             else f"--rom (theta_max = rom / 2): allowed {edge_units(e.allowed)}")
    if as_json:
        echo_json(data)
        return
    out = tables(soft_wrap=True)
    out.print(f"target climbing height {data['height_mm']:g} mm (eq. 3 at theta_max, gamma_c = 90 deg):")
    out.print(f"  with the design's d = {data['offset_mm']:g} mm: "
              f"shortest leg L = {data['leg_for_offset_mm']:.1f} mm")
    out.print(f"  over d {data['grid_d_mm'][0]:g}-{data['grid_d_mm'][1]:g} mm, L {data['grid_leg_mm'][0]:g}-"
              f"{data['grid_leg_mm'][1]:g} mm: shortest leg L = {data['best_leg_mm']:.1f} mm at "
              f"d = {data['best_offset_mm']:g} mm; "
              f"{100 * data['feasible_fraction']:.1f}% of the grid reaches it")


def register(root: typer.Typer) -> None:
    """Add `flipwalker design` (report) with its `surface` and `solve` subcommands to the root app."""
    root.add_typer(app, name="design")
