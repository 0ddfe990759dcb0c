"""The command layer both bodies share: ids, the queue, one outcome per command, and the safety rules.

The firmware and `flipwalker serve` both run this class, so the deadman, the e-stop latch and the
low-battery stop are one piece of code, not two copies. MicroPython-safe (see body.py). Not thread-safe:
the caller serialises submit/tick/telemetry (the firmware has one asyncio loop; the server holds a lock).
"""

import math

from flipwalker import protocol


class Controller:
    """Turns decoded JSON commands into sequencer work and keeps a record of each command's fate."""

    def __init__(self, body, sequencer):
        self.body = body
        self.sequencer = sequencer
        self._next_id = 1
        self._records = {}  # id -> record dict; final ones are forgotten after protocol.OUTCOMES_KEPT
        self._finished = []  # ids of final records, oldest first
        self._queue = []  # (record, command) of motion commands waiting
        self._current = None  # (record, command) running, or None
        self._drive_until = None  # body time at which the running drive/turn expires
        self._estop = False
        self.last_error = None
        self._battery = (0.0, 0.0)
        self._power = None  # why motion is not allowed on this power, or None
        self._read_battery()
        self._started = body.now()

    # -- commands -------------------------------------------------------------------------------------

    def answer(self, obj):
        """(HTTP status, record) both APIs answer POST /api/command with: 400 a protocol error, 409 refused
        by state (queue full, e-stop latched, low battery), 200 already final, 202 queued or running."""
        record, malformed = self._submit(obj)
        if malformed:
            return 400, record
        if record["status"] == protocol.REJECTED:
            return 409, record
        return (200 if record["status"] in protocol.FINAL else 202), record

    def submit(self, obj):
        """Take one decoded JSON value; return a copy of its record. Never raises for bad input."""
        return self._submit(obj)[0]

    def _submit(self, obj):
        """submit's work; returns (record copy, True if obj broke the protocol)."""
        name = obj.get("cmd") if isinstance(obj, dict) else None
        known = isinstance(name, str) and name in protocol.COMMANDS
        record = {"id": self._next_id, "cmd": name if known else None,
                  "status": protocol.QUEUED, "reason": None}
        self._next_id += 1
        self._records[record["id"]] = record
        try:
            command = protocol.parse_command(obj)
        except protocol.ProtocolError as error:
            self._finish(record, protocol.REJECTED, str(error))
            return dict(record), True
        name = command["cmd"]
        if name == "stop":
            self._cancel_all("stop")
            self._finish(record, protocol.DONE)
        elif name == "estop":
            self._estop = True
            self._cancel_all("estop")
            self._finish(record, protocol.DONE)
        elif name == "clear":
            self._estop = False
            self.last_error = None
            self._finish(record, protocol.DONE)
        else:
            refusal = self._refusal(command)
            if refusal:
                self._finish(record, protocol.REJECTED, refusal)
            elif name in protocol.DRIVE_COMMANDS:
                self._drive(record, command)
            else:
                self._queue.append((record, command))
                self._advance()
        return dict(record), False

    def _refusal(self, command):
        """Why a motion command cannot be taken now, or None (the sequencer's say on the present pose, when
        the command would start now)."""
        name = command["cmd"]
        if self._estop:
            return "emergency stop latched: send 'clear' first"
        if self._power:
            return self._power
        if name in protocol.DRIVE_COMMANDS:
            running = self._current
            if self._queue or (running and running[1]["cmd"] not in protocol.DRIVE_COMMANDS):
                return "busy: a gait motion is running or waiting; drive when it is done or send 'stop'"
        elif len(self._queue) >= protocol.QUEUE_MAX:
            return "queue full: %d motion commands already waiting" % protocol.QUEUE_MAX
        if self._current is None and not self._queue:
            return self.sequencer.refusal(command)
        return None

    def _drive(self, record, command):
        """Start a drive/turn now; one already running is superseded (the deadman refresh)."""
        previous = self._current
        if not self._start(record, command):
            return
        if previous:
            self._finish(previous[0], protocol.DONE, "superseded by #%d" % record["id"])
        self._drive_until = self.body.now() + command["duration"]

    def _start(self, record, command):
        """Hand `command` to the sequencer; True if it runs. A body that refuses fails the command."""
        try:
            self.sequencer.start(command)
        except Exception as error:  # the hardware edge may refuse (ValueError, OSError): never crash
            self._fail(record, "could not start: %s" % (error,))
            return False
        record["status"] = protocol.RUNNING
        self._current = (record, command)
        return True

    def outcome(self, command_id):
        """A copy of the latest record for `command_id`, or None if unknown or forgotten."""
        record = self._records.get(command_id)
        return dict(record) if record else None

    # -- the gait-rate loop ---------------------------------------------------------------------------

    def tick(self):
        """Advance the sequencer (its estimate too, when idle) and enforce the deadman and the battery."""
        self._read_battery()
        running = self._current
        if running and self._power:
            self.last_error = self._power
            self._cancel_all(self._power)
            running = None
        elif running and self._drive_until is not None and self.body.now() >= self._drive_until:
            self._halt()  # the deadman: no refresh arrived in time
            self._current = None
            self._finish(running[0], protocol.DONE)
            running = None
        try:
            result = self.sequencer.tick()
        except Exception as error:
            reason = "%s: %s" % (type(error).__name__, error)
            if running:
                self._fail(running[0], reason)
            else:
                self.last_error = "sensing: " + reason
            return
        if running and result is not None:
            self._current = None
            self._drive_until = None
            if result == protocol.DONE:
                self._finish(running[0], protocol.DONE)
            else:
                self._fail(running[0], protocol.failure_reason(str(result)))
                return
        self._advance()

    def _read_battery(self):
        """Refresh the cell reading; an unreadable monitor forbids motion like a flat cell does."""
        try:
            self._battery = self.body.battery()
        except Exception as error:  # the INA226 off the bus, say: we cannot know the cell is safe
            self._battery = (0.0, 0.0)
            self._power = "battery monitor unreadable: %s" % (error,)
            return
        volts = self._battery[0]
        if volts < protocol.LOW_BATTERY_V:
            self._power = "low battery: %.2f V is below %.2f V" % (volts, protocol.LOW_BATTERY_V)
        else:
            self._power = None

    def _advance(self):
        """Start the next queued motion if nothing runs."""
        while self._current is None and self._queue:
            record, command = self._queue.pop(0)
            self._start(record, command)

    def _fail(self, record, reason):
        """A motion failed: stop, record why, and cancel what was waiting (the pose is now uncertain)."""
        self.last_error = "#%d %s failed: %s" % (record["id"], record["cmd"], reason)
        self._finish(record, protocol.FAILED, reason)
        if self._current and self._current[0] is record:
            self._current = None
        self._cancel_all("#%d failed" % record["id"])

    def _cancel_all(self, reason):
        """Stop now and cancel the running and the waiting commands with `reason`."""
        self._halt()
        if self._current:
            self._finish(self._current[0], protocol.CANCELLED, reason)
            self._current = None
        for record, _ in self._queue:
            self._finish(record, protocol.CANCELLED, reason)
        self._queue = []

    def _halt(self):
        self._drive_until = None
        try:
            self.sequencer.halt()
        except Exception as error:  # keep the controller alive; report it unless an earlier cause is
            self.last_error = self.last_error or "halt: %s" % (error,)

    def _finish(self, record, status, reason=None):
        if record["status"] in protocol.FINAL:  # exactly one final outcome per command
            return
        record["status"] = status
        record["reason"] = reason
        self._finished.append(record["id"])
        while len(self._finished) > protocol.OUTCOMES_KEPT:
            self._records.pop(self._finished.pop(0), None)

    # -- telemetry ------------------------------------------------------------------------------------

    def telemetry(self):
        """The status record: exactly the keys of protocol.TELEMETRY_FIELDS, legs in degrees."""
        body = self.body
        running = self._current[1]["cmd"] if self._current else None
        if self._estop:
            mode = "estop"
        elif running in protocol.DRIVE_COMMANDS:
            mode = "driving"
        elif running:
            mode = "flipping"
        elif self.last_error:
            mode = "error"
        else:
            mode = "idle"
        imu = {}
        for segment in protocol.SEGMENTS:
            try:
                acc, gyro = body.imu(segment)
                imu[segment] = {"acc": _rounded(acc), "gyro": _rounded(gyro)}
            except Exception:  # the IMU is optional on the robot
                imu[segment] = None
        left, right = body.wheel_speeds()
        volts, amps = self._battery
        return {
            "uptime": round(body.now() - self._started, 3),
            "mode": mode,
            "config": self.sequencer.config,
            "legs": {s: round(math.degrees(body.leg_angle(s)), 2) for s in protocol.SEGMENTS},
            "imu": imu,
            "wheels": {"left": round(left, 3), "right": round(right, 3)},
            "battery": {"v": round(volts, 3), "i": round(amps, 3), "p": round(volts * amps, 3)},
            "queue": len(self._queue),
            "current": self._current[0]["id"] if self._current else None,
            "estop": self._estop,
            "last_error": self.last_error,
        }


def _rounded(values):
    return [round(v, 4) for v in values]


def http_outcome(command_id, record):
    """(HTTP status, JSON body) both APIs answer GET /api/command/{id} with, given outcome(command_id)."""
    if record is None:
        return 404, {"error": "no command with id %d (unknown, or older than the last %d)"
                     % (command_id, protocol.OUTCOMES_KEPT)}
    return 200, record
