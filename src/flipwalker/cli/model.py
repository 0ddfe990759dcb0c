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
    out: Annotated[Path, typer.Option(help="folder for flipwalker.xml, scene.xml and README.md")] = Path("model"),
    terrain: Annotated[str, typer.Option(help="terrain of scene.xml")] = "floor",
) -> None:
    """Write the robot (flipwalker.xml, with a home keyframe and visual and collision classes), a scene that
    includes it (scene.xml) and a README.md on the cable joint's switch, menagerie style.

    Open it with: python -m mujoco.viewer --mjcf DIR/scene.xml (the viewer alone pivots about one pair of
    ends; flipwalker run flat --view runs the switch)
    """
    from flipwalker.sim.model import export_readme, robot_xml, scene_xml

    design = preset(model)
    try:
        scene = scene_xml(design, terrain)  # an unknown terrain fails before anything is written
    except ValueError as e:
        fail(str(e))
    try:
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / "flipwalker.xml", out / "scene.xml", out / "README.md"]
        paths[0].write_text(robot_xml(design))
        paths[1].write_text(scene)
        paths[2].write_text(export_readme(design, terrain))
    except OSError as e:
        fail(f"cannot write to {out}: {e.strerror or e}")
    for path in paths:
        typer.echo(str(path))


def register(app: typer.Typer) -> None:
    """Add `model` to the root app."""
    app.add_typer(model_app, name="model")
