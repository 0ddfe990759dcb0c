"""Shared constants and helpers of the browser tests."""

from pathlib import Path

import pytest

from flipwalker.server import launch

TOKEN = "panel-test-token"
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"


def start_serve(*args):
    """A `flipwalker serve --port 0 ARGS` subprocess and the panel URL it printed."""
    try:
        return launch.serve(*args)
    except launch.LaunchError as e:
        pytest.fail(str(e))
