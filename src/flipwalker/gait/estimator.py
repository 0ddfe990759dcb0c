"""Configuration of the robot from what the body senses: the two IMUs (gravity direction) and the clock.

The gait needs to know whether the robot lies flat, is stacked (one segment upside down on the other)
or is mid-flip, which segment is on top, which one leads, and how far a flip has gone. Gravity seen by
each segment's accelerometer answers the first three; the sign of the pitch rate during a flip tells the
direction, and so which segment leads once the robot lies flat again. MicroPython-safe.
"""

import math

from flipwalker import protocol

G = protocol.GRAVITY
UP = 0.75  # a segment is face up (or face down) when gravity's normal component exceeds this share of g
STILL_RATE = 0.35  # rad/s: a segment whose gyro reads below this is at rest
STILL_ACC = 2.5  # m/s^2: and whose specific force differs from g by less than this
TURNED = math.pi / 4  # rad: a segment that turned more than this between two rests has flipped
QUIET_RATE = 0.08  # rad/s: quieter than at rest (STILL_RATE), and a bounce's apex reads more than this...
QUIET_JERK = 0.6  # m/s^2: ...and specific force that moves less than this between two readings: landed


def other(segment):
    """The other segment's name."""
    return "b" if segment == "a" else "a"


def tilt(acc):
    """Pitch of a segment from its accelerometer, rad: 0 face up, +-pi face down."""
    return math.atan2(acc[0], acc[2])


class Estimator:
    """Tracks pose, top, lead and flip progress. Call update() at the gait rate with fresh IMU readings."""

    def __init__(self, body, lead="a"):
        self.body = body
        self.lead = lead  # the segment in front (robot's forward direction) when last seen flat
        self.pose = "unknown"
        self.top = None
        self.face = {"a": "up", "b": "up"}  # "up", "down" or "edge" per segment
        self.still = {"a": True, "b": True}
        self.pitch = {"a": 0.0, "b": 0.0}
        self.rate = {"a": 0.0, "b": 0.0}  # pitch rate (gyro y), rad/s
        self._flip_sign = {"a": 0.0, "b": 0.0}  # integrated pitch rate since the segment last lay still
        self._turned = {"a": 0.0, "b": 0.0}  # that integral over the segment's last real turn, rad
        self._off_rest = {"a": 0.0, "b": 0.0}  # pitch off the nearest ideal rest (level, or upside down) when
        # it last lay still, rad, in the gyro's sense: a segment hanging off a ledge starts its flip there
        self._last = None
        self._before = None  # pose and top before the current flip began
        self.acc = {"a": None, "b": None}  # the last readings: specific force, m/s^2...
        self.gyro = {"a": None, "b": None}  # ...and rate, rad/s, in the segment's frame (odometry reads them)
        self._quiet_since = None  # body time since when both IMUs have read quiet (QUIET_*), or None
        self.update()

    def update(self):
        """Read both IMUs and refresh the estimate; returns self.pose."""
        now = self.body.now()
        dt = 0.0 if self._last is None else max(0.0, now - self._last)
        self._last = now
        quiet = True
        for s in ("a", "b"):
            acc, gyro = self.body.imu(s)
            norm = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
            self.pitch[s] = tilt(acc)
            if acc[2] > UP * G:
                self.face[s] = "up"
            elif acc[2] < -UP * G:
                self.face[s] = "down"
            else:
                self.face[s] = "edge"
            self.rate[s] = gyro[1]
            rate = math.sqrt(gyro[0] * gyro[0] + gyro[1] * gyro[1] + gyro[2] * gyro[2])
            self.still[s] = rate < STILL_RATE and abs(norm - G) < STILL_ACC
            last = self.acc[s]
            quiet = quiet and rate < QUIET_RATE and last is not None and max(
                abs(acc[i] - last[i]) for i in range(3)) < QUIET_JERK
            self.acc[s], self.gyro[s] = (acc[0], acc[1], acc[2]), (gyro[0], gyro[1], gyro[2])
            if self.still[s] and self.face[s] != "edge":
                if abs(self._flip_sign[s]) > TURNED:  # a turn, not a wobble: remember which way
                    self._turned[s] = self._flip_sign[s]
                self._flip_sign[s] = 0.0
                turned = -self.pitch[s]  # the accelerometer's pitch runs against the gyro's rate
                self._off_rest[s] = turned - math.pi * round(turned / math.pi)
            else:
                self._flip_sign[s] += gyro[1] * dt
        self._quiet_since = (self._quiet_since if self._quiet_since is not None else now) if quiet else None
        self._classify()
        return self.pose

    def quiet_for(self):
        """How long both IMUs have read quiet (hardly turning, specific force hardly changing), s: a robot that
        has landed reads quiet at once, one still bouncing or rocking does not."""
        return 0.0 if self._quiet_since is None else self._last - self._quiet_since

    def _classify(self):
        fa, fb = self.face["a"], self.face["b"]
        settled = self.still["a"] and self.still["b"]
        if fa == "up" and fb == "up" and settled:
            pose, top = "flat", None
        elif fa != fb and "edge" not in (fa, fb) and settled:
            pose, top = "stacked", ("a" if fa == "down" else "b")
        else:
            pose, top = "flipping", self.top
        if pose != "flipping" and self.pose == "flipping" and self._before is not None:
            self._after_flip(pose, top)
        if pose == "flipping" and self.pose != "flipping":
            self._before = (self.pose, self.top)
        self.pose, self.top = pose, top

    def _after_flip(self, pose, top):
        """Update which segment leads when a flip from stacked ends flat (the top one moved)."""
        was, was_top = self._before
        if was == "stacked" and pose == "flat" and was_top is not None:
            self.lead = was_top if self.turned_forward(was_top) else other(was_top)
        self._before = None

    def turned_forward(self, segment):
        """Whether `segment`'s last turn over (more than TURNED between two rests) went forward: a positive
        pitch rate, as when the trailing segment flips over the leading one."""
        return self._turned[segment] >= 0.0

    def flipping_segment(self):
        """The segment that is turning over now (the one that has turned most), or None."""
        if self.pose != "flipping":
            return None
        return "a" if abs(self._flip_sign["a"]) > abs(self._flip_sign["b"]) else "b"

    def turning_rate(self, segment):
        """How fast `segment` turns over (its pitch rate, unsigned), rad/s."""
        return abs(self.rate[segment])

    def progress(self, segment):
        """How far `segment` has turned on its way over, from the ideal rest pose it started nearest to (its
        integrated gyro plus its tilt at rest): 0 level (or upside down), 0.5 upright, 1 a half turn."""
        return min(1.0, abs(self._flip_sign[segment] + self._off_rest[segment]) / math.pi)

    def config(self):
        """The configuration record of protocol.TELEMETRY_FIELDS['config']."""
        progress = 0.0
        seg = self.flipping_segment()
        if seg is not None:
            progress = self.progress(seg)
        lead = self.lead if self.pose == "flat" else None
        return {"pose": self.pose, "top": self.top, "lead": lead, "progress": round(progress, 3)}
