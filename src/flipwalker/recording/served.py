"""What `flipwalker serve --log/--foxglove` records besides the gait's own ticks: the server's command records
on /commands (`CommandLog`), and a real robot known only through its telemetry (`TelemetryBody`).

The twin's runner taps the twin and logs every gait tick (flipwalker.server.runner). Behind `--robot` the
server sees what the robot's API says: each telemetry record of its /api/events becomes one Frame through a
TelemetryBody, without ground truth or camera (a robot's recording has no /scene, /tf or camera topics), and
what the telemetry does not carry (the commanded leg targets, the wheel duties) is NaN, not a guess.
"""

from __future__ import annotations

import math

from flipwalker import protocol
from flipwalker.gait.body import Body
from flipwalker.recording.channels import SEGMENTS

NAN = float("nan")
QUIET = ("keepalive",)  # sent five times a second while a motion runs: logged only when refused


class CommandLog:
    """Notes each answered command once on the recorder's /commands, and its final outcome once when it comes:
    "#12 leg segment=a angle=30: running", then "#12 leg: done". The lease ID is never written."""

    def __init__(self, recorder):
        self.recorder = recorder
        self.pending = {}  # id -> command name, for commands answered but not final yet

    def answered(self, obj, record):
        """The answer `record` the server gave to the decoded JSON `obj`."""
        name, status = record.get("cmd"), record.get("status")
        if name in QUIET and status == protocol.DONE:
            return
        args = ""
        if isinstance(obj, dict):
            args = " ".join("%s=%s" % (k, v) for k, v in obj.items() if k not in ("cmd", protocol.LEASE))
        text = ("#%s %s %s" % (record.get("id"), name or obj, args)).rstrip()
        self._note(status, "%s: %s" % (text, _status(record)))
        if status not in protocol.FINAL and isinstance(record.get("id"), int):
            self.pending[record["id"]] = name

    def seen(self, record):
        """A later record of a command (from outcome(id)); notes it once it is final."""
        if not isinstance(record, dict) or record.get("id") not in self.pending:
            return
        if record.get("status") in protocol.FINAL:
            self._note(record["status"], "#%d %s: %s" % (record["id"], self.pending.pop(record["id"]),
                                                         _status(record)))

    def poll(self, outcome):
        """seen(outcome(id)) for every pending id; an id the controller has forgotten is dropped."""
        for command_id in list(self.pending):
            record = outcome(command_id)
            if record is None:
                self.pending.pop(command_id, None)
            else:
                self.seen(record)

    def _note(self, status, text):
        level = {protocol.FAILED: "Error", protocol.REJECTED: "Warning", protocol.CANCELLED: "Warning"}
        self.recorder.note(level.get(status, "Info"), text)


def _status(record):
    return record.get("status") + (" (%s)" % record["reason"] if record.get("reason") else "")


class TelemetryBody(Body):
    """A Body that reads back the robot's last telemetry record (protocol.TELEMETRY_FIELDS) in SI units, for
    a Recorder's tap; it drives nothing. A segment without an IMU reads NaN."""

    def __init__(self, record):
        self.record = None
        self.update(record)

    def update(self, record):
        """The next telemetry record (a dict as /api/status answers it)."""
        self.record = record
        self.phase = record.get("mode") or ""
        self.config = record.get("config") or {}

    def now(self):
        return float(self.record["uptime"])

    def leg_angle(self, segment):
        return math.radians(self.record["legs"][segment])

    def wheel_speeds(self):
        wheels = self.record["wheels"]
        return float(wheels["left"]), float(wheels["right"])

    def imu(self, segment):
        imu = (self.record.get("imu") or {}).get(segment)
        if not imu:
            return (NAN, NAN, NAN), (NAN, NAN, NAN)
        return tuple(imu["acc"]), tuple(imu["gyro"])

    def battery(self):
        return float(self.record["battery"]["v"]), float(self.record["battery"]["i"])


class TelemetryGait:
    """What a robot's telemetry tells of its gait, in the shape recording.channels.gait_state reads: the
    mode as the phase, the configuration estimate, and no flip counts (the API does not give them)."""

    flips_ok = flips_failed = None

    def __init__(self, body):
        self.body = body
        self.odometry = self  # its pose() is the telemetry's

    def pose(self):
        """The robot's own dead-reckoned pose (telemetry "odom"), or None from a robot without it (or with
        anything but three numbers there)."""
        odom = self.body.record.get("odom")
        if not isinstance(odom, dict) or not all(type(odom.get(k)) in (int, float) for k in ("x", "y", "yaw")):
            return None
        return {k: float(odom[k]) for k in ("x", "y", "yaw")}

    @property
    def phase(self):
        return self.body.phase

    @property
    def config(self):
        return self.body.config


def unreadable(record):
    """Why `record` is not a telemetry record a TelemetryBody can read (a short text), or None: every field
    the recording reads is there and is a number (a robot's bug, or whatever answers at its address, must
    not end the recording)."""
    try:
        imus = [(record.get("imu") or {}).get(s) for s in SEGMENTS]
        axes = [list(imu[k]) for imu in imus if imu for k in ("acc", "gyro")]
        if any(len(a) != 3 for a in axes):
            return "an IMU without 3 axes"
        numbers = [record["uptime"], record["wheels"]["left"], record["wheels"]["right"], record["battery"]["v"],
                   record["battery"]["i"], *(record["legs"][s] for s in SEGMENTS), *(x for a in axes for x in a)]
    except (AttributeError, KeyError, TypeError, IndexError) as error:
        return "%s: %s" % (type(error).__name__, error)
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in numbers):
        return "a field is not a number"
    return None


class RobotLog:
    """A robot's recording from its telemetry: `telemetry(record)` logs one record as a Frame (the recorder's
    tap is made at the first record, whose uptime is the recording's start). A record it cannot read is
    skipped and counted (`skipped`), the first of them noted on /commands, and the recording goes on."""

    def __init__(self, recorder):
        self.recorder = recorder
        self.body = None
        self.skipped = 0

    def telemetry(self, record):
        why = unreadable(record)
        if why is not None:
            self.skipped += 1
            if self.skipped == 1:
                self.recorder.note("Warning", "robot telemetry record skipped (%s); later ones are counted "
                                   "only" % why)
            return None
        if self.body is None:
            self.body = TelemetryBody(record)
            tap = self.recorder.tap(self.body)
            tap.targets = {s: NAN for s in SEGMENTS}  # not in the telemetry: unknown, not folded
            tap.duties = (NAN, NAN)
            self.recorder.follow(TelemetryGait(self.body))
        else:
            self.body.update(record)
        return self.recorder(None)
