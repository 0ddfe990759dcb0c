"""The command protocol, described once: HTTP routes, commands with their arguments and ranges, telemetry.

The ESP32 firmware (microdot) and `flipwalker serve` (FastAPI) both expose exactly this API, and the panel
talks to either. This module runs on CPython and on MicroPython: no typing, dataclasses, enum or numpy.

Units at this edge are the user's: leg angles in degrees, wheel duty in [-1, 1], durations in seconds.
"""

API_VERSION = "1"

# Routes (method, path, what it does). Every /api/* route needs the token.
ROUTES = (
    ("GET", "/", "the control panel (HTML)"),
    ("GET", "/api/status", "telemetry record, see TELEMETRY_FIELDS"),
    ("POST", "/api/command", "one JSON command {'cmd': NAME, ...}; answers {'id', 'status'}"),
    ("GET", "/api/command/{id}", "that command's outcome"),
    ("GET", "/api/events", "server-sent events: one telemetry record per event"),
    ("GET", "/stream", "onboard camera as MJPEG (multipart/x-mixed-replace)"),
)

TOKEN_HEADER = "Authorization"  # value: "Bearer <token>"
TOKEN_QUERY = "token"  # for <img src="/stream?token=..."> and EventSource, which cannot set headers
MAX_BODY_BYTES = 1024  # a command larger than this is rejected with 413
BODY_TOO_LARGE = "a command may be at most %d bytes" % MAX_BODY_BYTES  # the 413's error text
QUEUE_MAX = 8  # motion commands waiting behind the running one; one more is rejected
OUTCOMES_KEPT = 64  # outcomes remembered for GET /api/command/{id}
GAIT_HZ = 50  # the gait's tick rate on both bodies (the twin's runs, the server's loop, the firmware's)
DEADMAN_S = 0.6  # a drive or turn stops unless refreshed within this time
MAX_DRIVE_S = 2.0  # longest duration one drive/turn command may ask for
LOW_BATTERY_V = 3.3  # below this cell voltage all motion stops (18650 cut-off with margin)
LEG_LIMIT_DEG = 135.0  # the DS3225's 270 degree range, either side of neutral

SEGMENTS = ("a", "b")
DIRECTIONS = ("forward", "backward")

# Command outcomes. "queued" and "running" are transient; the rest are final.
QUEUED, RUNNING, DONE, REJECTED, CANCELLED, FAILED = (
    "queued", "running", "done", "rejected", "cancelled", "failed")
FINAL = (DONE, REJECTED, CANCELLED, FAILED)

# Argument specs: name -> (kind, low, high, default). kind is "int", "float" or a tuple of choices.
# A default of None means the argument is required.
COMMANDS = {
    "flip_forward": {"steps": ("int", 1, 100, 4)},
    "flip_backward": {"steps": ("int", 1, 100, 4)},
    "step": {"direction": (DIRECTIONS, None, None, "forward")},
    "leg": {"segment": (SEGMENTS, None, None, None),
            "angle": ("float", -LEG_LIMIT_DEG, LEG_LIMIT_DEG, None)},
    "drive": {"left": ("float", -1.0, 1.0, None),
              "right": ("float", -1.0, 1.0, None),
              "duration": ("float", 0.0, MAX_DRIVE_S, 0.5)},
    "turn": {"speed": ("float", -1.0, 1.0, None),  # > 0 turns left (counter-clockwise seen from above)
             "duration": ("float", 0.0, MAX_DRIVE_S, 0.5)},
    "stop": {},
    "estop": {},
    "clear": {},
}

# Commands that move the robot by the gait (queued behind each other) and the ones that act at once.
MOTION_COMMANDS = ("flip_forward", "flip_backward", "step", "leg")
DRIVE_COMMANDS = ("drive", "turn")  # replace each other; the deadman stops them
IMMEDIATE_COMMANDS = ("stop", "estop", "clear")

COMMAND_HELP = {
    "flip_forward": "flip-walk forward: `steps` flips (4 = one full cycle)",
    "flip_backward": "flip-walk backward: `steps` flips (4 = one full cycle)",
    "step": "one flip step in `direction`",
    "leg": "move segment `segment`'s legs to `angle` degrees (-135..135)",
    "drive": "wheel duties `left`, `right` in -1..1 for `duration` s (deadman: refresh to keep going)",
    "turn": "turn on the spot at `speed` in -1..1 (> 0 left) for `duration` s",
    "stop": "stop all motion, cancel the queue",
    "estop": "emergency stop: stop everything and refuse motion until `clear`",
    "clear": "clear the emergency stop and the last error",
}

# Telemetry record: field -> meaning (units). GET /api/status returns a dict with these keys.
TELEMETRY_FIELDS = {
    "uptime": "seconds since the body started (s)",
    "mode": "idle | flipping | driving | estop | error",
    "config": "configuration estimate: {'pose': flat|stacked|flipping|unknown, 'top': a|b|None, "
              "'lead': a|b|None, 'progress': 0..1}",
    "legs": "leg angles {'a': deg, 'b': deg}",
    "imu": "per segment {'acc': [x, y, z] m/s^2, 'gyro': [x, y, z] rad/s} in the segment frame",
    "wheels": "wheel speeds {'left': rad/s, 'right': rad/s}",
    "battery": "{'v': V, 'i': A, 'p': W} at the cell, INA226 style",
    "queue": "number of motion commands waiting",
    "current": "id of the command running, or None",
    "estop": "True while the emergency stop is latched",
    "last_error": "text of the last error, or None",
}


class ProtocolError(ValueError):
    """A command that does not follow the protocol. The message says what and why; nothing moved."""


def _number(name, value, kind, low, high):
    """Check one numeric argument against its kind and range; return it converted."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ProtocolError("argument '%s' must be a number, got %r" % (name, value))
    if value != value or value in (float("inf"), float("-inf")):
        raise ProtocolError("argument '%s' must be finite, got %r" % (name, value))
    if kind == "int":
        if int(value) != value:
            raise ProtocolError("argument '%s' must be a whole number, got %r" % (name, value))
        value = int(value)
    else:
        value = float(value)
    if value < low or value > high:
        raise ProtocolError("argument '%s' = %r is out of range [%r, %r]" % (name, value, low, high))
    return value


def parse_command(obj):
    """Validate a decoded JSON command; return {'cmd': NAME, arg: value, ...} with defaults filled.

    Raises ProtocolError for anything else: not an object, unknown command, unknown, missing or
    out-of-range arguments. Nothing is clipped: a value out of range is refused, never moved to the limit.
    """
    if not isinstance(obj, dict):
        raise ProtocolError("a command must be a JSON object like {\"cmd\": \"stop\"}")
    name = obj.get("cmd")
    if not isinstance(name, str) or name not in COMMANDS:
        raise ProtocolError("unknown command %r; known: %s" % (name, ", ".join(sorted(COMMANDS))))
    spec = COMMANDS[name]
    for key in obj:
        if key != "cmd" and key not in spec:
            raise ProtocolError("command '%s' takes no argument '%s'; it takes: %s"
                                % (name, key, ", ".join(sorted(spec)) or "nothing"))
    out = {"cmd": name}
    for arg in spec:
        kind, low, high, default = spec[arg]
        if arg not in obj:
            if default is None:
                raise ProtocolError("command '%s' needs argument '%s'" % (name, arg))
            out[arg] = default
            continue
        value = obj[arg]
        if isinstance(kind, tuple):
            if value not in kind:
                raise ProtocolError("argument '%s' must be one of %s, got %r"
                                    % (arg, ", ".join(kind), value))
            out[arg] = value
        else:
            out[arg] = _number(arg, value, kind, low, high)
    return out


def decode_json(body):
    """The JSON value of a request body (bytes or str), for parse_command; ProtocolError if it is not JSON.

    Nesting deeper than CPython's parser recurses (RecursionError, a RuntimeError) is malformed too; MicroPython
    raises ValueError for every malformed body, undecodable bytes included."""
    import json  # here, not at the top: CPython's json imports re and enum, which the layers test forbids

    try:
        return json.loads(body)
    except (ValueError, RuntimeError) as error:
        raise ProtocolError("malformed JSON: %s" % (error,))


def presented_token(header, query):
    """The token a request presents: the TOKEN_HEADER's "Bearer <token>", else the TOKEN_QUERY value, else None.

    `header` and `query` are those values as the request has them (None when absent)."""
    if header and header.startswith("Bearer "):
        return header[len("Bearer "):]
    return query


def failure_reason(outcome):
    """The reason in a motion's "failed: <reason>" outcome (an outcome without that prefix, as it is)."""
    prefix = FAILED + ":"
    return outcome[len(prefix):].strip() if outcome.startswith(prefix) else outcome


def token_refused(given):
    """The 401 text for a request that presented `given` (None: no token) instead of the right one."""
    how = "send '%s: Bearer <token>' or ?%s=<token>" % (TOKEN_HEADER, TOKEN_QUERY)
    return ("token required: " if given is None else "wrong token: ") + how


MJPEG_BOUNDARY = "frame"
MJPEG_TYPE = "multipart/x-mixed-replace; boundary=" + MJPEG_BOUNDARY  # the /stream media type


def mjpeg_part(jpeg):
    """One JPEG as a part of the /stream multipart body, framed as the ESP32 camera web server frames it."""
    head = "--%s\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\n\r\n" % (MJPEG_BOUNDARY, len(jpeg))
    return head.encode() + jpeg + b"\r\n"
