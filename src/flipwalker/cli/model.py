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
    out: Annotated[Path, typer.Option(help="folder for the model's files (made if missing)")] = Path("model"),
    terrain: Annotated[str, typer.Option(help="terrain of scene.xml")] = "floor",
) -> None:
    """Write the robot (flipwalker.xml, with a home keyframe and visual and collision classes), a scene that
    includes it (scene.xml), a README.md on the cable joint's switch and the MuJoCo it needs, LICENSE,
    CHANGELOG.md and a preview (flipwalker.png): the folder MuJoCo Menagerie would take.

    Open it with: python -m mujoco.viewer --mjcf DIR/scene.xml (the viewer alone pivots about one pair of
    ends; flipwalker run flat --view runs the switch)
    """
    from flipwalker.sim import export as folder

    design = preset(model)
    try:
        made = folder.files(design, terrain)  # all of it before anything is written: an error loses nothing
    except ValueError as e:  # an unknown terrain
        fail(str(e))
    except Exception as e:  # noqa: BLE001 (the GL backend: mujoco raises its own errors)
        fail(f"cannot render the preview ({e}): set MUJOCO_GL=egl or osmesa, with libegl-mesa0 or libosmesa6")
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, content in made.items():
            path = out / name
            path.write_bytes(content) if isinstance(content, bytes) else path.write_text(content)
    except OSError as e:
        fail(f"cannot write to {out}: {e.strerror or e}")
    for name in made:
        typer.echo(str(out / name))


def register(app: typer.Typer) -> None:
    """Add `model` to the root app."""
    app.add_typer(model_app, name="model")
