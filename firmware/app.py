"""The robot's HTTP API over microdot: the routes of protocol.ROUTES with the same codes and bodies as
`flipwalker serve`, so the one panel drives either. Errors answer {"error": message}.

Every request passes gate.Gate first, as on the server (Host/Origin 403, token 401, 429 after repeated
wrong tokens); a command must be application/json (415). GuardedMicrodot gives each request READ_TIMEOUT_S
to arrive whole (408) and serves at most MAX_CONNECTIONS at once: an ESP32 has a handful of sockets. A new
connection is always served: when every place is taken, the least recently active connection without the
token is dropped (gate.victim, esp_http_server's LRU purge), so a stranger's idle sockets or panel fetches
can never keep the e-stop out; only when all hold the token is the newcomer refused (503).
"""

import asyncio
import os

import clock
from flipwalker import protocol
from flipwalker.gate import ANSWERING, RECEIVING, SILENT, Gate, content_type_refused, victim
from microdot import Microdot, Request, Response, redirect
from microdot.sse import sse_response

EVENT_PERIOD_S = 0.5
FRAME_PERIOD_S = 0.05
MAX_CONNECTIONS = 6  # lwIP on the ESP32 has about 10 sockets; the camera and the system need some too
PER_ADDRESS = 3  # connections without the token one address may hold before its own oldest go
BACKLOG = 2048  # connections the kernel queues for accept (CPython, the fakes); see start_server


def _error(code, message):
    return {"error": message}, code


class _TimedOut(Exception):
    pass


# CPython's asyncio.timeout reads what is already buffered without a task per read, so a request that came
# whole is read (and its token seen) in one go, before a newer connection can push it out; MicroPython's
# asyncio has only wait_for.
_timeout = getattr(asyncio, "timeout", None)


class _Seat:
    """One connection as gate.victim sees it; drop() closes it (its reading task then ends by itself). It
    is `fresh` until the loop has twice gone round (so has polled its socket at least once): a burst of
    accepts cannot push out an e-stop whose bytes are there but not yet read."""

    def __init__(self, writer, address):
        self.writer, self.address = writer, address
        self.trusted = self.dropped = False
        self.fresh = True
        self.stage = SILENT
        self.active = clock.ticks_ms()
        asyncio.create_task(self._settle())

    async def _settle(self):
        await asyncio.sleep(0)
        await asyncio.sleep(0)
        self.fresh = False

    def drop(self):
        self.dropped = True
        try:
            self.writer.close()
        except OSError:
            pass


class _Deadline:
    """A stream whose reads must all be done by `seconds` from now (the request's line, headers and body);
    each read done marks `seat` active."""

    def __init__(self, stream, seconds, seat):
        self.stream, self.seat = stream, seat
        self.end = clock.ticks_ms() + int(seconds * 1000)

    async def _within(self, read):
        left = clock.ticks_diff(self.end, clock.ticks_ms()) / 1000
        if left <= 0:
            raise _TimedOut()
        try:
            if _timeout is None:
                data = await asyncio.wait_for(read, left)
            else:
                async with _timeout(left):
                    data = await read
        except asyncio.TimeoutError:
            raise _TimedOut()
        self.seat.active = clock.ticks_ms()
        if self.seat.stage == SILENT:
            self.seat.stage = RECEIVING
        return data

    async def readline(self):
        return await self._within(self.stream.readline())

    async def readexactly(self, n):
        return await self._within(self.stream.readexactly(n))

    async def read(self, n=-1):
        return await self._within(self.stream.read(n))


class GuardedMicrodot(Microdot):
    """Microdot with a read timeout per request and a cap on the connections served at once (the oldest
    without the token make room for a newcomer). Its own handle_request (microdot's, plus the limits) also
    answers a malformed request with a JSON 400. `gate`: whose token marks a connection trusted (None: none)."""

    read_timeout_s = protocol.READ_TIMEOUT_S
    max_connections = MAX_CONNECTIONS
    per_address = PER_ADDRESS
    share = None  # gate.victim's: half the places
    gate = None

    def __init__(self):
        super().__init__()
        self.seats = []  # the connections open now

    async def start_server(self, host="0.0.0.0", port=5000, debug=False, ssl=None):
        """microdot's, with the listening socket tuned where it can be reached (CPython; _tune_listener)."""
        started = asyncio.create_task(self._tune_listener())
        try:
            await super().start_server(host, port, debug, ssl)
        finally:
            started.cancel()

    async def _tune_listener(self):
        """Widen the accept queue to BACKLOG (microdot leaves asyncio's 100: a flood that keeps more than that
        in flight fills it, the kernel drops the e-stop's SYN and the client sends it again only after 1 s)
        and, on Linux, set TCP_DEFER_ACCEPT as flipwalker serve does (a connection is handed over once its
        first bytes are in: else an e-stop accepted before its bytes came is a silent newcomer that the
        flood's next connections push out). The ESP32's lwIP has neither: its queue is a few entries."""
        while self.server is None:
            await asyncio.sleep(0)
        import socket

        for wrapped in getattr(self.server, "sockets", ()):  # asyncio's wrappers have no listen()
            sock = socket.socket(fileno=wrapped.fileno())
            if hasattr(socket, "TCP_DEFER_ACCEPT"):  # as flipwalker serve's listening_socket (Linux)
                sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_DEFER_ACCEPT, 1)
            sock.listen(BACKLOG)
            sock.detach()  # the fd stays the server's

    async def handle_request(self, reader, writer):
        peer = writer.get_extra_info("peername")
        seat = _Seat(writer, peer[0] if peer else None)
        self.seats.append(seat)
        try:
            while True:  # over the cap after a burst of fresh ones: as many as it takes
                chosen = victim(self.seats, seat, self.max_connections, self.per_address, self.share)
                if chosen is seat:
                    await _send(writer, Response({"error": "too many connections (at most %d, all with the "
                                                  "token): try again later" % self.max_connections}, 503))
                    return
                if chosen is None:
                    break
                chosen.drop()
            await self._serve(reader, writer, peer, seat)
        finally:
            self.seats.remove(seat)

    def _crowded(self):
        """More connections open than max_connections: a burst of fresh ones, which gate.victim spares until
        their bytes are read. A stranger's request read then is refused (503) rather than answered: the
        burst costs a short answer each, not a panel file each, so an e-stop queued behind it is reached
        sooner (CPython's asyncio accepts 100 at a time; answering them all put 0.9 s on an e-stop)."""
        return sum(1 for s in self.seats if not s.dropped) > self.max_connections

    async def _serve(self, reader, writer, peer, seat):
        """Read one request within the read timeout, answer it, close."""
        try:
            req = await Request.create(self, _Deadline(reader, self.read_timeout_s, seat), writer, peer)
        except _TimedOut:
            req, res = None, Response({"error": "the request did not arrive whole within %g s"
                                       % self.read_timeout_s}, 408)
        except OSError:
            req, res = None, None  # the client went away
        except Exception as error:  # a malformed request line or header, a line too long
            req, res = None, Response({"error": "malformed request: %s" % (error,)}, 400)
        else:
            if req is not None and self.gate is not None:
                seat.trusted = self.gate.admits(req.headers.get(protocol.TOKEN_HEADER),
                                                req.args.get(protocol.TOKEN_QUERY))
            seat.stage = ANSWERING
            if req is not None and not seat.trusted and self._crowded():
                res = Response({"error": "too many connections (at most %d): try again later"
                                % self.max_connections}, 503)
            else:
                res = await self.dispatch_request(req) if req is not None else None
        if res is not None and not seat.dropped:
            await _send(writer, res)
        else:
            await _close(writer)


async def _send(writer, res):
    try:
        if res != Response.already_handled:
            await res.write(writer)
    except OSError:
        pass
    await _close(writer)


async def _close(writer):
    try:
        await writer.aclose()
    except OSError:
        pass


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


def create_app(controller, token, panel_dir="panel", capture=None, camera_url="", names=(), gate=None):
    """The microdot app over `controller`. capture: a function giving one JPEG, or None (then camera_url).
    names: host names to serve besides IP addresses and localhost; gate: a gate.Gate of a test's own."""
    _robot.update(controller=controller, gate=gate or Gate(token, names), panel_dir=panel_dir,
                  capture=capture, camera_url=camera_url)
    Request.max_content_length = protocol.MAX_BODY_BYTES
    Request.max_body_length = protocol.MAX_BODY_BYTES
    app = GuardedMicrodot()
    app.gate = _robot["gate"]
    app.before_request(check_gate)
    for code, handler in ((400, bad_request), (404, not_found), (405, wrong_method), (413, too_large),
                          (500, internal)):
        app.errorhandler(code)(handler)
    app.get("/api/status")(status)
    app.post("/api/command")(command)
    app.get("/api/command/<int:command_id>")(outcome)
    app.get("/api/events")(events)
    app.get("/stream")(stream)
    app.get("/")(index)
    app.get("/<path:name>")(panel)
    return app


async def check_gate(request):
    """gate.Gate's answer for this request (None lets it through), on the body's monotonic clock."""
    headers = request.headers
    client = request.client_addr[0] if request.client_addr else None
    refused = _robot["gate"].refused(request.path, headers.get("Host"), headers.get("Origin"),
                                     headers.get(protocol.TOKEN_HEADER), request.args.get(protocol.TOKEN_QUERY),
                                     client, _robot["controller"].body.now())
    if refused is None:
        return None
    code, message = refused
    if code == 429:
        return {"error": message}, 429, {"Retry-After": str(int(_robot["gate"].lockout_s))}
    return _error(code, message)


async def bad_request(request):
    return _error(400, "malformed request")


async def internal(request):
    return _error(500, "internal error: see the serial console")


async def too_large(request):
    return _error(413, protocol.BODY_TOO_LARGE)


async def not_found(request):
    return _error(404, "no route %s" % request.path)


async def wrong_method(request):
    return _error(405, "method %s not allowed on %s" % (request.method, request.path))


async def status(request):
    return _robot["controller"].telemetry()


async def command(request):
    refused = content_type_refused(request.headers.get("Content-Type"))
    if refused:
        return _error(415, refused)
    try:
        obj = protocol.decode_json(request.body)
    except protocol.ProtocolError as error:
        return _error(400, str(error))
    status, record = _robot["controller"].answer(obj, request.client_addr[0] if request.client_addr else None)
    return record, status


async def outcome(request, command_id):
    code, body = protocol.http_outcome(command_id, _robot["controller"].outcome(command_id))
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
    camera = request.args.get("camera", "onboard")
    if camera != "onboard":  # the twin's server also has "chase", a view from outside the robot
        return _error(404, "camera %s: the robot has only its onboard camera (chase is twin only)" % camera)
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


# -- recovery: a bad config or hardware that does not answer ---------------------------------------------------

_recovery = {}

RECOVERY_PAGE = """<!doctype html><meta charset="utf-8"><title>FlipWalker: recovery</title>
<h1>FlipWalker is in recovery mode</h1><p>Nothing moves. The board did not start because:</p><pre>%s</pre>
<p>Fix config.json (flipwalker firmware build --config ...) and copy it again, then reset the board.</p>"""


def create_recovery_app(reason):
    """An app that answers every route with 503 and `reason` (the panel page with it, for a browser)."""
    _recovery["reason"] = reason
    app = GuardedMicrodot()
    app.route("/", methods=["GET"])(recovery_page)
    app.route("/<path:path>", methods=["GET", "POST", "PUT", "DELETE", "PATCH"])(recovery_answer)
    for code in (400, 404, 405, 413):
        app.errorhandler(code)(recovery_error)
    return app


async def recovery_page(request):
    text = _recovery["reason"].replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return RECOVERY_PAGE % text, 503, {"Content-Type": "text/html; charset=utf-8"}


async def recovery_answer(request, path):
    return await recovery_error(request)


async def recovery_error(request):
    return _error(503, "recovery mode, nothing moves: " + _recovery["reason"])
