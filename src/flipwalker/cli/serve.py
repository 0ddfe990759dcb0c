"""`flipwalker serve`: the main job, the web panel and HTTP API over the twin (or a real robot)."""

import os
import sys
from pathlib import Path

import typer

from flipwalker import paper

from flipwalker.cli.errors import Command, calibration_profile, fail, preset


def register(app: typer.Typer) -> None:
    """Add this area's commands to the root app."""

    @app.command(cls=Command)
    def serve(
        host: str = typer.Option("127.0.0.1", help="address to listen on (0.0.0.0 to reach it from a phone)"),
        port: int = typer.Option(8000, min=0, max=65535, help="TCP port; 0 picks a free one"),
        token: str = typer.Option(None, envvar="FLIPWALKER_TOKEN",
                                  help="API token; a fresh one is generated and printed if not given"),
        speed: float = typer.Option(1.0, help="simulated seconds per wall second (0 < speed <= 100)"),
        terrain: str = typer.Option("floor", help="the twin's world, e.g. floor, grass, rocks, snow, step (80 mm), "
                                    f"gap ({paper.GAP.value:g} mm), frame (slots to walk over), stage (Fig. 7's "
                                    f"{paper.STAGE.value:g} mm), coop_frame (Fig. 8's {paper.FRAME.value:g} mm slotted "
                                    "frame); the obstacles begin 75 mm ahead of Model L's front (a wrong name lists them)"),
        model: str = typer.Option("L", help="the robot: S (short legs) or L (long legs), Table 1"),
        seed: int = typer.Option(0, help="seed of the twin's world (terrain, sensor noise)"),
        robots: int = typer.Option(1, min=1, max=3, help="robots in the twin's world, side by side 400 mm apart: "
                                   "robot N's API and panel under /rN/ (the bare paths are robot 1's)"),
        fps: float = typer.Option(20.0, min=1.0, max=30.0, help="camera stream frames per second (the twin)"),
        robot: str = typer.Option(None, help="URL of a real robot: serve the panel and forward the API to it"),
        robot_token: str = typer.Option(None, envvar="FLIPWALKER_ROBOT_TOKEN",
                                        help="the robot's token (set at flash time), for --robot"),
        state: Path = typer.Option(None, "--state", help="file that keeps the e-stop and the command ids across "
                                   "restarts (default: $XDG_STATE_HOME/flipwalker/state.json)"),
        allow_host: list[str] = typer.Option([], "--allow-host", help="a host name to serve besides loopback and IP "
                                             "addresses (repeat for more), e.g. the machine's name on the LAN"),
        log: Path = typer.Option(None, "--log", help="record every gait tick (the robot's: every telemetry "
                                 "record) into a new MCAP file in this folder, for Foxglove"),
        foxglove: bool = typer.Option(False, "--foxglove", help="serve the same topics live over the Foxglove "
                                      "WebSocket protocol on 127.0.0.1, to clients with the token (the printed "
                                      "URL carries it)"),
        foxglove_port: int = typer.Option(None, "--foxglove-port", min=0, max=65535,
                                          help="port of --foxglove (default 8765; 0 picks a free one; implies "
                                          "--foxglove)"),
        foxglove_origin: list[str] = typer.Option([], "--foxglove-origin", metavar="ORIGIN", help="a web page's "
                                                  "origin allowed on --foxglove besides this machine's and "
                                                  "Foxglove's app (repeat for more), e.g. https://my.example.org"),
        calibration: str = typer.Option(None, "--calibration", metavar="FILE|NAME",
                                        help="build the twin's robot on this calibration profile (a JSON "
                                        "`flipwalker calibrate` wrote, or a shipped name; default: paper; datasheet: today's twin)"),
        spread: bool = typer.Option(False, "--spread/--nominal", help="--spread: the twin's robot is one drawn from "
                                    "the build's ranges (sim.trials; robot i of --robots from --seed + i x "
                                    "1000003), as each `run` seed is; --nominal (the default): the mean robot"),
    ) -> None:
        """Serve the control panel and the robot's HTTP API over the simulated robot, in real time."""
        from flipwalker.cli.logs import open_serve_logs
        from flipwalker.server.app import listening_socket, new_token

        token = token or new_token()
        design = preset(model)
        if robots > 1 and (robot or log is not None or foxglove or foxglove_port is not None):
            fail("--robots: a world of twins only, unrecorded (leave out --robot, --log and --foxglove)")
        twin, state = _twin_robot(robot, calibration, spread, seed, robots), _state_file(state)
        if foxglove and foxglove_port is None:
            from flipwalker.recording.live import DEFAULT_PORT

            foxglove_port = DEFAULT_PORT
        _check_before_the_port(speed, robot, foxglove_origin, foxglove or foxglove_port is not None)
        try:
            sock = listening_socket(host, port)
        except OSError as error:
            fail("cannot listen on %s:%d: %s" % (host, port, error.strerror or error))
        recorder, path = open_serve_logs(log, foxglove_port, {
            "body": "robot at " + robot if robot else "twin", "model": design.name, "terrain": terrain, "seed": seed},
            token, foxglove_origin)
        try:
            backend = _backend(robot, robot_token, design, terrain, seed, speed, fps, state, recorder, robots, *twin)
        except ImportError as error:
            _close(recorder)
            fail("the twin needs the [sim] extra (%s); try: python3 scripts/run.py" % error)
        except (ValueError, RuntimeError, OSError) as error:
            _close(recorder)
            fail(str(error))
        app, notes = _app(backend, token, [h.lower() for h in allow_host], robots, _notes(path, foxglove_port, recorder))
        _serve(app, sock, token, robot, notes)


def _check_origins(origins, live):
    """--foxglove-origin: only with --foxglove, each an origin as a browser sends it (scheme://host[:port])."""
    from urllib.parse import urlsplit

    if origins and not live:
        fail("--foxglove-origin: an origin allowed on --foxglove; add --foxglove")
    for origin in origins:
        parts = urlsplit(origin)
        if parts.scheme not in ("http", "https") or not parts.netloc or parts.path or parts.query:
            fail(f"--foxglove-origin {origin}: an origin is scheme://host[:port], e.g. https://app.example.org")


def _state_file(state):
    """The state file (--state, else default_state()), its folder made; one line, exit 2, if it cannot be."""
    try:
        state = state or default_state()
        state.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        fail("cannot keep the state in %s: %s" % (state, error.strerror or error))
    return state


def _app(backend, token, names, robots, notes):
    """(the ASGI app over `backend`, the notes to print): one robot's, or --robots N's under /rN/."""
    from flipwalker.server.app import create_app

    if robots == 1:
        return create_app(backend, token, names=names), notes
    from flipwalker.server.robots import Robots

    return Robots(backend, token, names), notes + ["robots: " + ", ".join(
        "/r%d/" % (i + 1) for i in range(robots)) + " (the panel's selector switches between them)"]


def default_state():
    """$XDG_STATE_HOME/flipwalker/state.json (~/.local/state when XDG_STATE_HOME is unset)."""
    root = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(root) / "flipwalker" / "state.json"


def _twin_robot(robot, calibration, spread, seed, robots):
    """(the calibration profile, each robot's drawn trial or None) of the twin --calibration and --spread ask
    for; one line, exit 2, where they are asked of a real robot."""
    if robot and (calibration is not None or spread):
        fail("--calibration and --spread build the twin; a real robot (--robot) is its own")
    if not spread:
        return calibration_profile(calibration), None
    from flipwalker.sim.physics import robot_seed
    from flipwalker.sim.trials import draw

    return calibration_profile(calibration), [draw(robot_seed(seed, i)) for i in range(robots)]


def _notes(path, foxglove_port, recorder):
    """What serve prints under its URL about the recording and the Foxglove port."""
    notes = []
    if path is not None:
        notes.append("recording to %s (readable once the server stops)" % path)
    if foxglove_port is not None:
        live = next(s for s in recorder.sinks if hasattr(s, "url"))
        notes.append("Foxglove WebSocket: %s (subprotocol foxglove.sdk.v1 or foxglove.websocket.v1)" % live.url)
    return notes


def _backend(robot, robot_token, design, terrain, seed, speed, fps, state, recorder=None, robots=1, profile=None,
             trials=None):
    """A RobotBackend for --robot, else a TwinBackend over a started TwinRunner (its robot on `profile`, drawn
    as `trials` say: one per robot, None for the mean robot); both log to `recorder`. With `robots` > 1: a list
    of TwinBackends, one per robot of one World."""
    from flipwalker.server.backends import RobotBackend, TwinBackend

    if robot:
        _check_robot(robot)
        return RobotBackend(robot, robot_token, recorder=recorder)
    from flipwalker.server.runner import TwinRunner

    if robots > 1:
        runners = TwinRunner.build_world(design, robots, terrain=terrain, seed=seed, speed=speed, fps=fps, state=state,
                                         profile=profile, trials=trials)
        return [TwinBackend(r.start()) for r in runners]
    runner = TwinRunner.build(design, terrain=terrain, seed=seed, speed=speed, fps=fps, state=state,
                              recorder=recorder, profile=profile, trial=None if trials is None else trials[0])
    return TwinBackend(runner.start())


def _check_before_the_port(speed, robot, origins, foxglove):
    """The cheap checks, before the port is taken: a bad option says so even where the port is busy."""
    from flipwalker.server.runner import check_speed

    _check_origins(origins, foxglove)
    try:
        check_speed(speed)
        _check_robot(robot)
    except ValueError as error:
        fail(str(error))


def _check_robot(robot):
    """Raise ValueError unless --robot (None: the twin) is an http(s) URL."""
    if robot and not robot.startswith(("http://", "https://")):
        raise ValueError("--robot must be an http:// or https:// URL, got %r" % robot)


def _close(recorder):
    if recorder is not None:
        recorder.close()


def _serve(app, sock, token, robot, notes=()):
    """Run uvicorn on the bound socket after printing where the panel is."""
    import uvicorn

    from flipwalker.server import serving

    host, port = sock.getsockname()[:2]
    shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host
    what = "robot at " + robot if robot else "the twin"
    typer.echo("FlipWalker panel over %s: http://%s:%d/#token=%s" % (what, shown, port, token))
    typer.echo("token: %s   (API docs: http://%s:%d/docs)" % (token, shown, port))
    if shown != host:
        typer.echo("listening on every interface: from a phone, use this machine's address instead of %s" % shown)
    for note in notes:
        typer.echo(note)
    sys.stdout.flush()
    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame):  # Ctrl-C: end the open streams first, then shut down
            app.state.closing.set()
            super().handle_exit(sig, frame)

    Server(serving.config(app, timeout_graceful_shutdown=3)).run(sockets=[sock])
