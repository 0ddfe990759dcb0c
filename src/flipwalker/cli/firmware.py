"""`flipwalker firmware`: bundle the ESP32 firmware (MicroPython) for copying onto the robot with mpremote."""

from pathlib import Path

import typer

from flipwalker.cli.console import tables
from flipwalker.cli.kit import echo_json
from flipwalker.cli.errors import Command, Group, fail, preset

firmware_app = typer.Typer(cls=Group, no_args_is_help=True,
                           help="The robot's MicroPython firmware: bundle it for the ESP32.")


@firmware_app.command(cls=Command)
def build(
    out: Path = typer.Option(..., "--out", help="folder to write the bundle to (new, empty, or an older bundle)"),
    token: str = typer.Option(None, envvar="FLIPWALKER_ROBOT_TOKEN",
                              help="API token the robot will demand; if not given, an older bundle's in --out is kept, "
                                   "else a fresh one is generated and printed"),
    new_token: bool = typer.Option(False, "--new-token", help="generate a fresh token even over an older bundle"),
    wifi: str = typer.Option("ap", help="ap: the robot opens its own network; sta: it joins --ssid"),
    ssid: str = typer.Option("flipwalker", help="network name to open (ap) or to join (sta)"),
    password: str = typer.Option("", help="WPA2 password, 8-63 characters; without it (mode ap) one is generated "
                                 "and printed: the access point is never open"),
    camera_url: str = typer.Option("", help="camera stream the panel shows when the board has no camera module"),
    config: Path = typer.Option(None, "--config", help="JSON file of more settings for config.json (pins, imu, gait; "
                                "see firmware/config.py), kept across rebuilds"),
    mpy: bool = typer.Option(False, "--mpy", help="ship the compiled .mpy files (less RAM on the ESP32) instead of .py"),
    model: str = typer.Option("L", "--model", help="the robot, S or L (Table 1): config.json's gait is its "
                              "gait.settings.settings_for, as the twin's; --config's gait wins"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object instead of a table"),
) -> None:
    """Bundle firmware/, protocol.py, gate.py, gait/, the panel and microdot into OUT, each .py checked with
    mpy-cross -march=xtensawin, plus config.json with the token, Wi-Fi and the model's gait; print the sizes
    in bytes."""
    from flipwalker.firmware_build import BuildError, build as build_bundle, robot_settings

    design = preset(model)
    try:
        settings = robot_settings(config) if config else None
        report = build_bundle(out, token, wifi, ssid, password, camera_url, mpy, settings, new_token, design)
    except (BuildError, OSError) as error:
        fail(str(error))
    if as_json:
        echo_json(report)
        return
    _print(report)


def _print(report):
    from rich.table import Table

    table = Table(title="firmware bundle in %s (mpy-cross -march=%s: all compile)" % (report["out"], report["arch"]))
    for column in ("file", "source bytes", ".mpy bytes", "shipped bytes"):
        table.add_column(column, justify="left" if column == "file" else "right")
    for entry in report["files"]:
        table.add_row(entry["path"], str(entry["bytes"]), "" if entry["mpy_bytes"] is None else str(entry["mpy_bytes"]),
                      str(entry["shipped_bytes"]))
    console = tables()
    console.print(table)
    console.print("by part: " + ", ".join("%s %d" % kv for kv in sorted(report["groups"].items())))
    console.print("total: [bold]%d bytes[/bold] to copy" % report["total_bytes"])
    console.print("gait: Model %s's (gait.settings.settings_for) in config.json" % report["design"])
    if report["token_generated"]:
        console.print("API token (generated; it is in config.json): [bold]%s[/bold]" % report["token"], soft_wrap=True)
    elif report["token_kept"]:
        console.print("API token (kept from the bundle that was there; --new-token for a fresh one): [bold]%s[/bold]"
                      % report["token"], soft_wrap=True)
    if report["wifi_password"]:
        console.print("Wi-Fi: the robot opens WPA2 network '%s', passphrase (generated): [bold]%s[/bold]"
                      % (report["ssid"], report["wifi_password"]), soft_wrap=True)
    else:
        console.print("Wi-Fi: if it cannot join '%s' the robot opens WPA2 network 'flipwalker', passphrase: "
                      "[bold]%s[/bold]" % (report["ssid"], report["ap_password"]), soft_wrap=True)
    console.print("deploy: cd %s && mpremote cp -r * : + reset   (see README)" % report["out"])


def register(app: typer.Typer) -> None:
    """Add this area's commands to the root app."""
    app.add_typer(firmware_app, name="firmware")
