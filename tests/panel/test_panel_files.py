"""The panel's files as the ESP32 serves them too: small, self-contained, relative URLs onto protocol.ROUTES."""

import re
from importlib import resources

from flipwalker import protocol

FILES = ("index.html", "panel.js", "panel.css")
FLASH_BUDGET = 32 * 1024  # bytes; the ESP32 keeps the panel in its ~1.5 MB MicroPython filesystem beside the code


def text(name):
    return resources.files("flipwalker.panel").joinpath(name).read_text()


def test_panel_fits_the_flash_budget():
    assert sum(len(text(name).encode()) for name in FILES) < FLASH_BUDGET


def test_no_absolute_or_external_urls():
    for name in FILES:
        source = text(name)
        assert not re.search(r"https?://", source), name  # no CDN: the robot's access point has no internet
        assert not re.search(r"""(src|href|fetch\(|EventSource\()\s*=?\s*["']/""", source), name


def test_panel_uses_only_the_protocol_routes():
    source = text("panel.js")
    used = set(re.findall(r'"(api/[a-z]+/?|stream)', source))
    routes = {path.lstrip("/").split("{")[0] for _, path, _ in protocol.ROUTES}
    # and the twin's own /api/twin, asked only to know whether to offer the chase camera: the robot answers
    # it 404 (tests/firmware/test_fw_routes.py), and the panel then says "chase: twin only" (test_panel_browser);
    # and /api/robots, which only a server of several robots answers (serve --robots N): elsewhere no selector
    assert used and used <= routes | {"api/twin", "api/robots"}, used - routes
    for name in protocol.COMMANDS:  # a button (or key) for every command
        assert name in text("index.html") + source, name
