"""`flipwalker model export` and `flipwalker run`: the twin's MJCF and its measured runs (the climbing
runs are in cli/climbs.py).

Millimetres and degrees at this edge; SI inside. Errors are one line on stderr with exit code 2.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from flipwalker.cli import climbs
from flipwalker.cli.designs import with_design
from flipwalker.cli.errors import Command, Group, fail, preset
from flipwalker.cli.logs import open_logs
from flipwalker.sim.terrain import TERRAINS

MODES = ("flip", "drive")
FLIP_ONLY = ("advance_per_cycle_m", "flips_ok", "flips_failed")  # rows that say nothing about a drive


def _export(model: str, out: Path, terrain: str) -> list[Path]:
    from flipwalker.sim.model import robot_xml, scene_xml

    design = preset(model)
    try:
        scene = scene_xml(design, terrain)  # an unknown terrain fails before anything is written
    except ValueError as e:
        fail(str(e))
    try:
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / "flipwalker.xml", out / "scene.xml"]
        paths[0].write_text(robot_xml(design))
        paths[1].write_text(scene)
    except OSError as e:
        fail(f"cannot write to {out}: {e.strerror or e}")
    return paths


def _video_hook(path: Path, fps: int = 30):
    """A frame hook that records a chase camera at `fps` into `path`; returns (hook, close)."""
    import imageio.v2 as imageio

    from flipwalker.sim.views import ChaseCamera  # flipwalker.sim picks the GL back end before mujoco loads

    state = {"writer": None, "camera": None, "next": 0.0}

    def hook(twin):
        if twin.now() < state["next"]:
            return
        state["next"] = twin.now() + 1.0 / fps
        if state["writer"] is None:
            state["writer"] = imageio.get_writer(str(path), fps=fps, macro_block_size=8)
            state["camera"] = ChaseCamera(twin, 640, 480)
        state["writer"].append_data(state["camera"].frame())

    def close():
        if state["writer"] is not None:
            state["writer"].close()
            state["camera"].close()

    return hook, close


def _viewer_hook():
    """A frame hook that keeps a passive MuJoCo viewer in step with the run (desktop only)."""
    import mujoco.viewer

    state = {"viewer": None}

    def hook(twin):
        if state["viewer"] is None:
            state["viewer"] = mujoco.viewer.launch_passive(twin.model, twin.data)
        state["viewer"].sync()

    return hook


def register(app: typer.Typer) -> None:
    """Add `model` and `run` to the root app."""
    model_app = typer.Typer(cls=Group, no_args_is_help=True, help="The twin's MuJoCo model (MJCF).")
    run_app = typer.Typer(cls=Group, no_args_is_help=True,
                          help="Measured, seeded runs of the twin (the paper's Section IV trials).")
    app.add_typer(model_app, name="model")
    app.add_typer(run_app, name="run")

    @model_app.command("export", cls=Command)
    def export(
        model: Annotated[str, typer.Option(help="S or L (Table 1)")] = "L",
        out: Annotated[Path, typer.Option(help="folder for flipwalker.xml and scene.xml")] = Path("model"),
        terrain: Annotated[str, typer.Option(help="terrain of scene.xml")] = "floor",
    ) -> None:
        """Write the robot (flipwalker.xml) and a scene that includes it (scene.xml), menagerie style.

        Open it with: python -m mujoco.viewer --mjcf DIR/scene.xml
        """
        for path in _export(model, out, terrain):
            typer.echo(str(path))

    @run_app.command("flat", cls=Command)
    @with_design
    def flat(
        design,
        terrain: Annotated[str, typer.Option(help="ground: " + ", ".join(TERRAINS))] = "floor",
        cycles: Annotated[int, typer.Option(min=1, max=100, help="flip-walking cycles of 4 flips")] = 4,
        mode: Annotated[str, typer.Option(help="flip (flip-walk) or drive (2.5 m on the wheels)")] = "flip",
        distance: Annotated[Optional[float], typer.Option(
            help="run until this distance, in mm, instead of --cycles (drive: default 2500)")] = None,
        seed: Annotated[int, typer.Option(min=0, help="seed of sensor noise and biases")] = 0,
        video: Annotated[Optional[Path], typer.Option(help="record a chase-camera MP4 here")] = None,
        view: Annotated[bool, typer.Option("--view", help="watch in the passive MuJoCo viewer")] = False,
        log: Annotated[Optional[Path], typer.Option(help="record the run here as MCAP, for Foxglove")] = None,
        csv: Annotated[Optional[Path], typer.Option(help="write the scalar channels here, a row per gait tick")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    ) -> None:
        """Flip-walk (or drive) Model L or S, or any variant, on the epoxy floor (or --terrain) and print the
        measured figures."""
        if terrain not in TERRAINS:
            fail(f"--terrain {terrain!r}: allowed {', '.join(TERRAINS)}")
        if mode not in MODES:
            fail(f"--mode {mode!r}: allowed {', '.join(MODES)}")
        if distance is not None and not 0 < distance <= 50000:
            fail(f"--distance {distance:g} mm: allowed 0 < distance <= 50000")
        hooks, closers = [], []
        if video is not None:
            if video.suffix.lower() != ".mp4":
                fail(f"--video {video}: the file name must end in .mp4")
            hook, close = _video_hook(video)
            hooks.append(hook)
            closers.append(close)
        if view:
            if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                fail("--view needs a desktop display (DISPLAY is not set); use --video out.mp4 instead")
            hooks.append(_viewer_hook())
        recorder = open_logs(log, csv, {"model": design.name, "terrain": terrain, "mode": mode, "seed": seed})
        if recorder is not None:
            closers.append(recorder.close)

        def frame_hook(twin):
            for h in hooks:
                h(twin)

        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        from flipwalker import scenarios
        from flipwalker.sim import SimulationError

        with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed:.0f}/{task.total:.0f}"),
                      TimeElapsedColumn(), disable=as_json, transient=True) as bar:
            task = bar.add_task("flip-walking" if mode == "flip" else "driving", total=1)

            def progress(done, total):
                if mode == "drive":
                    bar.update(task, completed=done * 1000, total=total * 1000)
                else:
                    bar.update(task, completed=done, total=total or done + 1)

            try:
                if mode == "drive":
                    result = scenarios.run_drive(design, distance=(distance or 2500.0) / 1000.0, seed=seed,
                                                 terrain=terrain, frame_hook=frame_hook if hooks else None,
                                                 progress=progress, recorder=recorder)
                else:
                    result = scenarios.run_flip(design, cycles=cycles, seed=seed, terrain=terrain,
                                                distance=None if distance is None else distance / 1000.0,
                                                frame_hook=frame_hook if hooks else None, progress=progress,
                                                recorder=recorder)
            except SimulationError as e:
                fail(str(e))
            except (OSError, RuntimeError) as e:
                fail(f"{type(e).__name__}: {e}")
            finally:
                for close in closers:
                    close()
        data = result.as_dict()
        if as_json:
            typer.echo(json.dumps(data))
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"FlipWalker {design.name} on the {terrain}: {mode}, seed {seed}")
        table.add_column("figure")
        table.add_column("value", justify="right")
        for key in ("segment_length_m", "speed_bl_per_s", "advance_per_cycle_m", "distance_m", "flips_ok", "flips_failed",
                    "cost_of_transport", "energy_j", "sim_seconds", "wall_seconds", "max_joint_error_m",
                    "outcome"):
            if mode == "drive" and key in FLIP_ONLY:
                continue
            value = data[key]
            table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
        Console().print(table)

    @run_app.command("cot", cls=Command)
    @with_design
    def cot(
        design,
        seed: Annotated[int, typer.Option(min=0, help="seed of sensor noise and biases")] = 0,
        as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    ) -> None:
        """Predict the cost of transport over 2.5 m, flipping and driving, beside the paper's figures (which
        are Model L's)."""
        from flipwalker import scenarios
        from flipwalker.sim import SimulationError

        try:
            data = scenarios.cost_of_transport(design, seed=seed)
        except SimulationError as e:
            fail(str(e))
        if as_json:
            typer.echo(json.dumps(data))
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"Cost of transport, FlipWalker {design.name}, 2.5 m of floor (twin: prediction)")
        for col in ("mode", "twin CoT", "paper CoT", "gap", "twin BL/s", "paper BL/s", "idle J", "motors J"):
            table.add_column(col, justify="right")
        for mode, r in data.items():  # (each carries model and segment_length_m for scripts)
            table.add_row(mode, f"{r['twin_cot']:.2f}", f"{r['paper_cot']:.2f}", f"{r['gap']:+.0%}",
                          f"{r['twin_speed_bl_per_s']:.2f}", f"{r['paper_speed_bl_per_s']:.2f}",
                          f"{r['idle_energy_j']:.0f}", f"{r['motor_energy_j']:.0f}")
        Console().print(table)

    climbs.register(run_app)
