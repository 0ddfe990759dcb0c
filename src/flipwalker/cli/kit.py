"""What every command's --json has in common: one JSON object on stdout, saying what it ran on."""

import json

import typer

from flipwalker.versions import stamped


def echo_json(data: dict) -> None:
    """Print `data` as one line of JSON with "versions" (flipwalker, mujoco, numpy) added."""
    typer.echo(json.dumps(stamped(data)))
