"""`flipwalker model export`: the twin's MJCF, menagerie style (robot file apart from the scene)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from flipwalker.cli.errors import Command, Group, fail, preset

model_app = typer.Typer(cls=Group, no_args_is_help=True, help="The twin's MuJoCo model (MJCF).")


@model_app.command("export", cls=Command)
def export(
    model: Annotated[str, typer.Option(help="S or L (Table 1)")] = "L",
    out: Annotated[Path, typer.Option(help="folder for flipwalker.xml and scene.xml")] = Path("model"),
    terrain: Annotated[str, typer.Option(help="terrain of scene.xml")] = "floor",
) -> None:
    """Write the robot (flipwalker.xml) and a scene that includes it (scene.xml), menagerie style.

    Open it with: python -m mujoco.viewer --mjcf DIR/scene.xml
    """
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
    for path in paths:
        typer.echo(str(path))


def register(app: typer.Typer) -> None:
    """Add `model` to the root app."""
    app.add_typer(model_app, name="model")
