"""`flipwalker sitl`: the firmware bundle run against the twin, the ESP32 faked at its pins and registers
(flipwalker.sitl, docs/sitl.md). It serves the firmware's own panel and API on a local port until Ctrl-C,
or with --walk N flip-walks N cycles through that API and prints what `flipwalker run flat` prints; with
--maneuver NAME it does that maneuver on its experiment's ground and prints what that experiment prints."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, err, fail
from flipwalker.cli.kit import echo_json
from flipwalker.sim.terrain import TERRAINS
from flipwalker.sitl.faults import FAULTS
from flipwalker.sitl.maneuvers import MANEUVERS, grounds, world

TABLE = ("advance_per_cycle_m", "speed_bl_per_s", "flips_ok", "flips_failed", "cost_of_transport", "sim_seconds",
         "wall_seconds", "outcome")


@with_design
def sitl(
    design,
    terrain: Annotated[str, typer.Option(help="ground: " + ", ".join(TERRAINS))] = "floor",
    seed: Annotated[int, typer.Option(min=0, help="seed of the twin (a physical trial, as run flat)")] = 0,
    spread: Annotated[bool, typer.Option("--spread/--nominal", help="the seed draws the robot (run flat's "
                                         "default) or runs the mean robot")] = True,
    lockstep: Annotated[bool, typer.Option("--lockstep", help="the twin moves only while the firmware waits, "
                                           "by exactly that wait: deterministic, as fast as the host runs")] = False,
    speed: Annotated[float, typer.Option(min=0.05, max=20.0, help="real time times this (not with --lockstep)")] = 1.0,
    walk: Annotated[Optional[int], typer.Option(min=1, max=100, metavar="CYCLES", help="flip-walk this many "
                                                "cycles through the firmware's HTTP API, print the result, stop")] = None,
    port: Annotated[Optional[int], typer.Option(min=1, max=65535, help="the firmware's TCP port (default: a "
                                                "free one); it listens on every interface, as on the robot")] = None,
    maneuver: Annotated[Optional[str], typer.Option(metavar="NAME", help="do this maneuver through the API on "
                                                    "its experiment's ground (cross_gap: run gap's gap; climb_step: "
                                                    "a 50 mm step 80 mm ahead; travel: to a line 2 m ahead), print "
                                                    "that experiment's result, stop: " + ", ".join(MANEUVERS))] = None,
    fault: Annotated[Optional[str], typer.Option(metavar="NAME", help="inject a fault 1 s into a walk or a "
                                                 "drive and print what the firmware did: " + ", ".join(FAULTS))] = None,
    serial: Annotated[bool, typer.Option("--serial/--quiet", help="show the board's serial console on stderr")] = True,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object (with --walk)")] = False,
) -> None:
    """Run the firmware exactly as `flipwalker firmware build` bundles it against the twin: servo pulses,
    motor pins, I2C registers, watchdog, clock and Wi-Fi faked at the board's edge (docs/sitl.md)."""
    import io
    import sys

    from flipwalker.firmware_build import BuildError
    from flipwalker.sim import SimulationError
    from flipwalker.sitl.ground import ApiError
    from flipwalker.sitl.session import Session

    if terrain not in TERRAINS:
        fail(f"--terrain {terrain!r}: allowed {', '.join(TERRAINS)}")
    _check_scenario(walk, maneuver, fault, terrain, as_json)
    console = sys.stderr if serial else io.StringIO()
    try:
        where = terrain if maneuver is None else world(maneuver, design, terrain)
        with Session(design, where, seed, lockstep, speed, port, spread) as session:
            if fault is not None:
                result = session.fault(fault, serial=console)
            elif maneuver is not None:
                result = session.maneuver(maneuver, serial=console)
            elif walk is None:
                err.print(f"firmware on the twin: http://127.0.0.1:{session.port}/  token {session.token}  "
                          "(Ctrl-C stops it)", soft_wrap=True, highlight=False)
                session.run(serial=console)
                return
            else:
                result = session.walk(walk, serial=console)
    except (BuildError, SimulationError, ApiError, OSError, RuntimeError, ValueError) as error:
        fail(f"{type(error).__name__}: {error}")
    if as_json:
        echo_json(result)
        return
    for key in TABLE if walk is not None else [k for k in result if k not in ("phases", "sitl")]:
        value = result[key]
        typer.echo(f"{key:>22}  {value:.4g}" if isinstance(value, float) else f"{key:>22}  {value}")


def _check_scenario(walk, maneuver, fault, terrain, as_json) -> None:
    """One clear line for options that do not go together: one scenario at a time, on a ground it runs on."""
    given = [name for name, value in (("--walk", walk), ("--maneuver", maneuver), ("--fault", fault)) if value]
    if len(given) > 1:
        fail(f"{' and '.join(given)}: give one of them")
    if fault is not None and fault not in FAULTS:
        fail(f"--fault {fault!r}: allowed {', '.join(FAULTS)}")
    if maneuver is not None and maneuver not in MANEUVERS:
        fail(f"--maneuver {maneuver!r}: allowed {', '.join(MANEUVERS)}")
    if maneuver is not None and terrain not in grounds(maneuver):
        fail(f"--terrain {terrain!r}: {maneuver} runs on {', '.join(grounds(maneuver))}")
    if as_json and not given:
        fail("--json prints a walk's, a maneuver's or a fault's result: give --walk, --maneuver or --fault")


def register(app: typer.Typer) -> None:
    """Add `flipwalker sitl` to the root app."""
    app.command("sitl", cls=Command)(sitl)
