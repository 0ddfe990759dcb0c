"""`flipwalker serve`: the main job, the web panel and HTTP API over the twin (or a real robot)."""

import os
import sys
from pathlib import Path

import typer

from flipwalker.cli.errors import Command, fail, preset


def register(app: typer.Typer) -> None:
    """Add this area's commands to the root app."""

    @app.command(cls=Command)
    def serve(
        host: str = typer.Option("127.0.0.1", help="address to listen on (0.0.0.0 to reach it from a phone)"),
        port: int = typer.Option(8000, min=0, max=65535, help="TCP port; 0 picks a free one"),
        token: str = typer.Option(None, envvar="FLIPWALKER_TOKEN",
                                  help="API token; a fresh one is generated and printed if not given"),
        speed: float = typer.Option(1.0, help="simulated seconds per wall second (0 < speed <= 100)"),
        terrain: str = typer.Option("floor", help="the twin's world, e.g. floor, grass, rocks, snow, step, gap "
                                    "(a wrong name lists them)"),
        model: str = typer.Option("L", help="the robot: S (short legs) or L (long legs), Table 1"),
        seed: int = typer.Option(0, help="seed of the twin's world (terrain, sensor noise)"),
        fps: float = typer.Option(20.0, min=1.0, max=30.0, help="camera stream frames per second (the twin)"),
        robot: str = typer.Option(None, help="URL of a real robot: serve the panel and forward the API to it"),
        robot_token: str = typer.Option(None, envvar="FLIPWALKER_ROBOT_TOKEN",
                                        help="the robot's token (set at flash time), for --robot"),
        state: Path = typer.Option(None, "--state", help="file that keeps the e-stop and the command ids across "
                                   "restarts (default: $XDG_STATE_HOME/flipwalker/state.json)"),
        allow_host: list[str] = typer.Option([], "--allow-host", help="a host name to serve besides loopback and IP "
                                             "addresses (repeat for more), e.g. the machine's name on the LAN"),
    ) -> None:
        """Serve the control panel and the robot's HTTP API over the simulated robot, in real time."""
        from flipwalker.server.app import create_app, listening_socket, new_token

        token = token or new_token()
        design = preset(model)
        try:
            state = state or default_state()
            state.parent.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            fail("cannot keep the state in %s: %s" % (state, error.strerror or error))
        try:
            backend = _backend(robot, robot_token, design, terrain, seed, speed, fps, state)
        except ImportError as error:
            fail("the twin needs the [sim] extra (%s); try: python3 scripts/run.py" % error)
        except (ValueError, RuntimeError, OSError) as error:
            fail(str(error))
        try:
            sock = listening_socket(host, port)
        except OSError as error:
            fail("cannot listen on %s:%d: %s" % (host, port, error.strerror or error))
        _serve(create_app(backend, token, names=[h.lower() for h in allow_host]), sock, token, robot)


def default_state():
    """$XDG_STATE_HOME/flipwalker/state.json (~/.local/state when XDG_STATE_HOME is unset)."""
    root = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(root) / "flipwalker" / "state.json"


def _backend(robot, robot_token, design, terrain, seed, speed, fps, state):
    """A RobotBackend for --robot, else a TwinBackend over a started TwinRunner."""
    from flipwalker.server.backends import RobotBackend, TwinBackend

    if robot:
        if not robot.startswith(("http://", "https://")):
            raise ValueError("--robot must be an http:// or https:// URL, got %r" % robot)
        return RobotBackend(robot, robot_token)
    from flipwalker.server.runner import TwinRunner

    runner = TwinRunner.build(design, terrain=terrain, seed=seed, speed=speed, fps=fps, state=state)
    return TwinBackend(runner.start())


def _serve(app, sock, token, robot):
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
    sys.stdout.flush()
    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame):  # Ctrl-C: end the open streams first, then shut down
            app.state.closing.set()
            super().handle_exit(sig, frame)

    Server(serving.config(app, timeout_graceful_shutdown=3)).run(sockets=[sock])
