"""The FastAPI app: protocol.ROUTES over a backend (the twin or a robot), the panel, token access.

Every request passes gate.Gate first, as on the firmware: a Host or Origin that is not ours is 403
(DNS rebinding, cross-site pages), and every /api/* route and /stream need the token (`Authorization:
Bearer <token>`, or `?token=` for the panel's <img> and EventSource, which cannot set headers), with 429
after repeated wrong ones. Errors are JSON `{"error": message}` with a 4xx status; a bad request can never
reach a 500.
"""

import asyncio
import json
import secrets
import socket
import threading
import time
from contextlib import aclosing, asynccontextmanager
from importlib import resources
from typing import Literal

from fastapi import Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response, StreamingResponse
from fastapi_offline import FastAPIOffline
from starlette.exceptions import HTTPException

from flipwalker import protocol
from flipwalker.gate import Gate, content_type_refused, needs_token
from flipwalker.server.backends import BackendError
from flipwalker.server.runner import CAMERAS, SEED_MAX

PANEL_FILES = {"index.html": "text/html; charset=utf-8", "panel.js": "text/javascript; charset=utf-8",
               "panel.css": "text/css; charset=utf-8"}
EVENT_PERIOD_S = 0.1  # 10 Hz: smooth enough for the panel's drawing of a flip


LEASE_SCHEMA = {"type": "string", "minLength": 1, "maxLength": protocol.LEASE_MAX_CHARS,
                "pattern": "^[A-Za-z0-9_-]+$", "description": "the lease ID the answer that took the lease gave"}


def command_schema():
    """JSON Schema of one command, made from protocol.COMMANDS so OpenAPI says what the protocol says."""
    variants = []
    for name, spec in protocol.COMMANDS.items():
        properties, required = {"cmd": {"const": name}, protocol.LEASE: LEASE_SCHEMA}, ["cmd"]
        for arg, (kind, low, high, default) in spec.items():
            if isinstance(kind, tuple):
                prop = {"enum": list(kind)}
            elif kind == protocol.LEASE:
                prop = LEASE_SCHEMA
            else:
                prop = {"type": "integer" if kind == "int" else "number", "minimum": low, "maximum": high}
            if default is None:
                required.append(arg)
            else:
                prop["default"] = default
            properties[arg] = prop
        variants.append({"type": "object", "title": name, "description": protocol.COMMAND_HELP[name],
                         "properties": properties, "required": required, "additionalProperties": False})
    return {"oneOf": variants}


ERROR = {"content": {"application/json": {"schema": {
    "type": "object", "properties": {"error": {"type": "string"}}, "required": ["error"]}}}}
RECORD = {"content": {"application/json": {"schema": {"type": "object", "properties": {
    "id": {"type": "integer"}, "cmd": {"type": ["string", "null"]},
    "status": {"enum": [protocol.QUEUED, protocol.RUNNING, *protocol.FINAL]},
    "reason": {"type": ["string", "null"]},
    "lease": {"type": "string", "description": "only in the answer of the command that took the lease"}}}}}}

STATUS = {"content": {"application/json": {"schema": {
    "type": "object", "required": list(protocol.TELEMETRY_FIELDS),
    "properties": {name: {"description": text} for name, text in protocol.TELEMETRY_FIELDS.items()}}}}}


BEARER = {"token": {"type": "http", "scheme": "bearer", "description": "the token `flipwalker serve` printed "
                    "(the robot's: `flipwalker firmware build`'s); the panel's link carries it as #token=..."}}


def with_security(openapi):
    """`openapi` (FastAPI's schema builder) whose schema declares the bearer token and puts it on every
    operation the gate guards, so Swagger's Authorize button sends it with "Try it out"."""
    def schema():
        spec = openapi()
        spec.setdefault("components", {})["securitySchemes"] = BEARER
        for path, operations in spec["paths"].items():
            if needs_token(path):
                for operation in operations.values():
                    operation["security"] = [{name: []} for name in BEARER]
        return spec

    return schema


def error(code, message):
    return JSONResponse({"error": message}, status_code=code)


async def until(closing, parts):
    """`parts` until the `closing` event is set, then close them (a stream must end before the server).

    An empty part is a tick of a source that has nothing new: it is not sent, but lets the check run.
    """
    async with aclosing(parts):
        async for part in parts:
            if closing.is_set():
                return
            if part:
                yield part


class Gatekeeper:
    """ASGI middleware: gate.Gate's checks before any route (the panel and /docs too), in the event loop's
    thread (the Gate keeps its count of wrong tokens unlocked)."""

    def __init__(self, app, gate):
        self.app, self.gate = app, gate

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        request = Request(scope)
        headers = request.headers
        client = request.client.host if request.client else None
        refused = self.gate.refused(scope["path"], headers.get("host"), headers.get("origin"),
                                    headers.get(protocol.TOKEN_HEADER),
                                    request.query_params.get(protocol.TOKEN_QUERY), client, time.monotonic())
        if refused is None:
            return await self.app(scope, receive, send)
        code, message = refused
        response = error(code, message)
        if code == 401:
            response.headers["WWW-Authenticate"] = "Bearer"
        elif code == 429:
            response.headers["Retry-After"] = str(int(self.gate.lockout_s))
        await response(scope, receive, send)


def create_app(backend, token, names=(), gate=None, robots=None):
    """The app over `backend` (TwinBackend or RobotBackend), guarded by `token`.

    names: host names to serve besides loopback and IP addresses (gate.host_allowed); gate: a
    gate.Gate to use instead (a test's own limits, or the one all robots share); robots: (every robot's
    name, this one's) where this app is one robot of several (server.robots), for GET /api/robots. Set `app.state.closing` (a threading.Event) before
    shutting the server down: the camera stream and the event stream then end by themselves instead of
    being cancelled by uvicorn.
    """
    if not isinstance(token, str) or not token:
        raise ValueError("a non-empty token is required")
    gate = gate or Gate(token, names)
    closing = threading.Event()

    @asynccontextmanager
    async def lifespan(app):
        await backend.start()
        yield
        await backend.close()

    # /docs and /redoc with Swagger UI and ReDoc from the fastapi-offline package, not a CDN: a laptop on the
    # robot's access point (or any machine without internet) gets the same pages
    # redirect_slashes off: behind `serve --robots`, /r2/api/command/ was redirected to /api/command, robot 1's
    app = FastAPIOffline(title="FlipWalker API", version=protocol.API_VERSION, lifespan=lifespan, redirect_slashes=False,
                  description="The robot's HTTP API (protocol.py), served over the MuJoCo twin or "
                  "forwarded to the real robot. /api/* and /stream need the token: header "
                  "`Authorization: Bearer <token>` or query `?token=<token>`.")
    app.state.closing = closing
    app.state.token_ok = lambda given: gate.admits(None, given)  # serving: whose connections stay
    app.openapi = with_security(app.openapi)
    app.add_middleware(Gatekeeper, gate=gate)
    _errors(app)
    _panel(app)
    _commands(app, backend)
    _streams(app, backend, closing)
    _extras(app, backend, robots)
    return app


def _errors(app):
    """Every error as the protocol's one-line JSON body."""

    @app.exception_handler(HTTPException)
    async def http_error(request, exc):
        return error(exc.status_code, str(exc.detail))

    @app.exception_handler(RequestValidationError)
    async def validation_error(request, exc):
        where = "; ".join("%s: %s" % (".".join(str(p) for p in e["loc"]), e["msg"]) for e in exc.errors())
        return error(422, "invalid request: " + where)

    @app.exception_handler(BackendError)
    async def backend_error(request, exc):
        return error(exc.code, exc.message)


def _panel(app):
    """The control panel's files, as the firmware serves them."""

    def panel_route(path, name):
        async def panel_file():
            data = resources.files("flipwalker.panel").joinpath(name).read_bytes()
            return Response(data, media_type=PANEL_FILES[name], headers={"Cache-Control": "no-cache"})

        app.get(path, include_in_schema=False)(panel_file)

    panel_route("/", "index.html")
    for name in PANEL_FILES:
        panel_route("/" + name, name)


def _commands(app, backend):
    """GET /api/status, POST /api/command and GET /api/command/{id}."""

    @app.get("/api/status", summary="telemetry record (protocol.TELEMETRY_FIELDS)",
             responses={200: STATUS, 401: ERROR})
    async def status():
        return await backend.status()

    @app.post("/api/command", summary="submit one command; answers its record",
              status_code=202,
              openapi_extra={"requestBody": {"required": True, "content": {
                  "application/json": {"schema": command_schema()}}}},
              responses={200: RECORD, 202: RECORD, 400: RECORD, 401: ERROR, 409: RECORD, 413: ERROR,
                         415: ERROR, 429: ERROR, 503: ERROR})
    async def command(request: Request):
        refused = content_type_refused(request.headers.get("content-type"))
        if refused:
            return error(415, refused)
        length = request.headers.get("content-length")
        if length is not None and (not length.isdigit() or int(length) > protocol.MAX_BODY_BYTES):
            return error(413, protocol.BODY_TOO_LARGE)
        body = b""
        async for chunk in request.stream():
            body += chunk
            if len(body) > protocol.MAX_BODY_BYTES:
                return error(413, protocol.BODY_TOO_LARGE)
        try:
            obj = protocol.decode_json(body)
        except protocol.ProtocolError as exc:
            return error(400, str(exc))
        code, record = await backend.command(obj, request.client.host if request.client else None)
        return JSONResponse(record, status_code=code)

    @app.get("/api/command/{id}", summary="that command's latest record",
             responses={200: RECORD, 401: ERROR, 404: ERROR})
    async def outcome(id: int):  # noqa: A002 - the name protocol.ROUTES gives the path parameter
        code, record = await backend.outcome(id)
        return JSONResponse(record, status_code=code)


def _streams(app, backend, closing):
    """GET /api/events (telemetry) and GET /stream (a camera), both ending when `closing` is set."""

    @app.get("/api/events", summary="server-sent events: telemetry every 0.1 s",
             response_class=StreamingResponse, responses={401: ERROR})
    async def events():
        async def records():
            yield "retry: 1000\n\n"
            while True:
                try:
                    yield "data: %s\n\n" % json.dumps(await backend.status())
                except BackendError as exc:
                    yield "event: error\ndata: %s\n\n" % json.dumps({"error": exc.message})
                await asyncio.sleep(EVENT_PERIOD_S)

        return StreamingResponse(until(closing, records()), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-cache"})

    @app.get("/stream", summary="a camera as MJPEG (multipart/x-mixed-replace): the onboard one, or over the "
             "twin the chase camera", response_class=StreamingResponse, responses={401: ERROR, 404: ERROR, 503: ERROR})
    async def stream(camera: Literal[CAMERAS] = Query("onboard", description="onboard, or chase (twin only: a "
                                                      "third-person view that follows segment a)")):
        media_type, parts = await backend.stream(camera)
        return StreamingResponse(until(closing, parts), media_type=media_type,
                                 headers={"Cache-Control": "no-cache"})


def _extras(app, backend, robots):
    """GET /api/robots where this app is one robot of several; /api/twin and its reset over the twin."""
    if robots is not None:
        @app.get("/api/robots", summary="several robots only: their names (each serves this API under "
                 "/<name>/) and this one's", responses={401: ERROR})
        async def robot_names():
            return {"robots": list(robots[0]), "this": robots[1]}

    if backend.twin:
        @app.get("/api/twin", summary="twin only: segment poses, the odometry's start (odom_start) and the truth "
                 "in its frame (true_odom), sim time, real-time factor, camera fps, health", responses={401: ERROR})
        async def twin_state():
            return await backend.state()

        @app.post("/api/twin/reset", summary="twin only: stop and reset the pose",
                  responses={401: ERROR, 422: ERROR})
        async def twin_reset(seed: int | None = Query(None, ge=0, le=SEED_MAX)):
            await backend.reset(seed)
            return {"reset": True, "seed": seed}


DEFER_ACCEPT_S = 1  # a connection silent this long is handed over anyway (then the read timeout runs)


def listening_socket(host, port):
    """A listening TCP socket for uvicorn (port 0 picks a free one, which the caller can then print).

    It listens at once, so a client that reads the printed URL and connects before uvicorn's loop runs
    waits in the backlog instead of being refused.

    It must say IPPROTO_TCP: asyncio sets TCP_NODELAY only on sockets whose proto is TCP, and without it
    every response (headers and body written apart) waits ~40 ms for the client's delayed ACK.

    Where the system has it (Linux), TCP_DEFER_ACCEPT: the kernel hands a connection over only once its
    first bytes are in (or after DEFER_ACCEPT_S of silence), so serving's connection cap judges every new
    connection by what it sent, token included. Without it, an e-stop whose client was descheduled between
    connect and send was a silent newcomer, and a flood's next few connections pushed it out before its
    bytes came (1 try in 4 runs of tests/server/test_server_flood.py); and idle sockets, which cost the
    kernel a SYN-queue entry each, no longer take places from anyone.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if hasattr(socket, "TCP_DEFER_ACCEPT"):
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_DEFER_ACCEPT, DEFER_ACCEPT_S)
        sock.bind((host, port))
        sock.listen(128)
    except OSError:
        sock.close()
        raise
    return sock


def new_token():
    """A fresh random token for `flipwalker serve`."""
    return secrets.token_urlsafe(12)
