"""The robot's HTTP API over microdot: the routes of protocol.ROUTES with the same codes and bodies as
`flipwalker serve`, so the one panel drives either. Errors answer {"error": message}.
"""

import asyncio
import os

from flipwalker import protocol
from flipwalker.gait.controller import http_outcome
from microdot import Microdot, Request, Response, redirect
from microdot.sse import sse_response

EVENT_PERIOD_S = 0.5
FRAME_PERIOD_S = 0.05


def _error(code, message):
    return {"error": message}, code


def _same(a, b):
    """Compare two strings in time independent of where they differ."""
    if len(a) != len(b):
        return False
    diff = 0
    for x, y in zip(a, b):
        diff |= ord(x) ^ ord(y)
    return diff == 0


class _Frames:
    """The camera as multipart/x-mixed-replace parts (an async iterator: MicroPython has no async generators)."""

    def __init__(self, capture):
        self.capture = capture

    def __aiter__(self):
        return self

    async def __anext__(self):
        await asyncio.sleep(FRAME_PERIOD_S)
        return protocol.mjpeg_part(self.capture())


# The robot this process serves. The handlers are module-level functions, not closures, because microdot
# asks inspect.iscoroutinefunction, and MicroPython's inspect says False for closures (microdot would then
# try a thread executor that MicroPython does not have).
_robot = {}


def create_app(controller, token, panel_dir="panel", capture=None, camera_url=""):
    """The microdot app over `controller`. capture: a function giving one JPEG, or None (then camera_url)."""
    _robot.update(controller=controller, token=token, panel_dir=panel_dir, capture=capture,
                  camera_url=camera_url)
    Request.max_content_length = protocol.MAX_BODY_BYTES
    Request.max_body_length = protocol.MAX_BODY_BYTES
    app = Microdot()
    app.before_request(check_token)
    for code, handler in ((404, not_found), (405, wrong_method), (413, too_large)):
        app.errorhandler(code)(handler)
    app.get("/api/status")(status)
    app.post("/api/command")(command)
    app.get("/api/command/<int:command_id>")(outcome)
    app.get("/api/events")(events)
    app.get("/stream")(stream)
    app.get("/")(index)
    app.get("/<path:name>")(panel)
    return app


async def check_token(request):
    if not (request.path.startswith("/api/") or request.path == "/stream"):
        return None
    given = protocol.presented_token(request.headers.get(protocol.TOKEN_HEADER),
                                     request.args.get(protocol.TOKEN_QUERY))
    if given is None or not _same(given, _robot["token"]):
        return _error(401, protocol.token_refused(given))
    return None


async def too_large(request):
    return _error(413, protocol.BODY_TOO_LARGE)


async def not_found(request):
    return _error(404, "no route %s" % request.path)


async def wrong_method(request):
    return _error(405, "method %s not allowed on %s" % (request.method, request.path))


async def status(request):
    return _robot["controller"].telemetry()


async def command(request):
    try:
        obj = protocol.decode_json(request.body)
    except protocol.ProtocolError as error:
        return _error(400, str(error))
    status, record = _robot["controller"].answer(obj)
    return record, status


async def outcome(request, command_id):
    code, body = http_outcome(command_id, _robot["controller"].outcome(command_id))
    return body, code


async def events(request):
    try:
        limit = int(request.args.get("limit", "0"))
    except ValueError:
        return _error(400, "limit must be a whole number")
    return sse_response(request, _send_events, limit)


async def _send_events(request, sse, limit):
    """Telemetry every EVENT_PERIOD_S while the client listens; limit > 0 ends after that many events."""
    while True:
        await sse.send(_robot["controller"].telemetry())
        limit -= 1
        if limit == 0:
            return
        await asyncio.sleep(EVENT_PERIOD_S)


async def stream(request):
    if _robot["capture"] is not None:
        return _Frames(_robot["capture"]), 200, {"Content-Type": protocol.MJPEG_TYPE}
    if _robot["camera_url"]:
        return redirect(_robot["camera_url"])
    return _error(404, "this board has no camera module; set camera_url in config.json")


async def index(request):
    return _panel_file(_robot["panel_dir"], "index.html")


async def panel(request, name):
    return _panel_file(_robot["panel_dir"], name)


def _panel_file(panel_dir, name):
    """A file of the bundled panel; names are looked up in the folder's listing, never joined blindly."""
    parts = name.split("/")
    folder = panel_dir
    for part in parts[:-1]:
        if part in ("", ".", "..") or part not in _listing(folder):
            return _error(404, "no file %s" % name)
        folder += "/" + part
    if parts[-1] not in _listing(folder):
        return _error(404, "no file %s" % name)
    return Response.send_file(folder + "/" + parts[-1], max_age=0)


def _listing(folder):
    try:
        return os.listdir(folder)
    except OSError:
        return ()
