"""Where the robot is, from what it senses (the paper's future work: flipping complicates localization).

Position: each flip that lands as it should carries the robot a quarter of a cycle's advance along its
heading (a flip moves the pair's middle by half a segment), and the wheels carry it drive_speed x duty
while segment a (the wheeled one) is not upside down (a drive is the one motion running, so nothing
flips). The robot has no wheel encoders, and the cell current does not tell a rolling robot from a stuck
one (gait.wheels.Traction's share of the starting peak read 0.74-0.82 in two of six 0.4 m drives on the
twin's floor, 0.77-0.85 on grass where the robot did not move): a drive that does not carry the robot is
counted as if it did.

Heading: the robot turns as the world's vertical component of its gyro rate (less its bias) says, read
on the segment that has tumbled least since the last rest (the one on the ground: a flipping segment's
turn is about a level axis and no yaw, and its vertical blurs). A segment's vertical (the world's up in
its frame) is its gyro integrated in 3-D from where its accelerometer last saw gravity at rest, not the
accelerometer itself, which a drive's shaking and a flip's swing move about. At rest the readings feed the
biases, and the robot is not turning; the verticals are levelled once, as the rest ends, from its last
readings. x forward and y left of where it started, yaw counter-clockwise from there
(benchmarks/odometry.py measures it). MicroPython-safe.
"""

import math

BIAS_TAU = 2.0  # s: the gyro bias is the mean of all rest so far, then a running mean of this long
MIN_ACC = 4.0  # m/s^2: a segment reading less specific force than this is in the air: its up is unknown


class Odometry:
    """Dead reckoning over a gait.estimator.Estimator; the Sequencer calls update() each tick, flipped()
    for each flip that landed as it should and wheels() for each wheel command."""

    def __init__(self, estimator, settings):
        self.estimator = estimator
        self.settings = settings  # the Sequencer's: cycle_advance, drive_speed
        self.x = self.y = self.yaw = 0.0
        self._bias = {"a": [0.0, 0.0, 0.0], "b": [0.0, 0.0, 0.0]}
        self._up = {"a": None, "b": None}  # the world's vertical in each segment's frame (unknown until a rest)
        self._gravity = None  # the last rest tick's accelerometer readings, until the rest ends and levels _up
        self._tumbled = {"a": 0.0, "b": 0.0}  # rad turned about level axes since the last rest
        self._rested = 0.0  # s of rest the bias is the mean of (at most BIAS_TAU)
        self._duty = 0.0  # the wheels' mean duty, signed
        self._wheels_on = False  # the wheels are commanded at all (a turn has zero mean duty)
        self._last = None

    def reset(self):
        """Here is the origin, heading 0; the gyro biases are kept."""
        self.x = self.y = self.yaw = 0.0
        self._up = {"a": None, "b": None}
        self._gravity = None

    def wheels(self, left, right):
        self._duty, self._wheels_on = 0.5 * (left + right), left != 0.0 or right != 0.0

    def flipped(self, forward):
        self._move((1.0 if forward else -1.0) * self.settings["cycle_advance"] / 4.0)

    def update(self):
        """Integrate since the last call, from the estimator's readings of this tick."""
        est = self.estimator
        now = est.body.now()
        dt = 0.0 if self._last is None else max(0.0, now - self._last)
        self._last = now
        if not self._wheels_on and est.pose in ("flat", "stacked") and est.still["a"] and est.still["b"]:
            self._rest(dt)
            return
        if self._gravity is not None:
            self._up, self._gravity = {s: _vertical(self._gravity[s]) for s in ("a", "b")}, None
        yaws = {s: self._turn(s, dt) for s in ("a", "b") if self._up[s] is not None}
        if yaws:
            self.yaw += yaws[min(yaws, key=self._tumbled.get)]
        if self._duty != 0.0 and est.face["a"] != "down":  # a drive is the one motion running: nothing flips
            self._move(self.settings["drive_speed"] * self._duty * dt)

    def pose(self):
        """{"x": m, "y": m, "yaw": rad in (-pi, pi]}."""
        yaw = math.atan2(math.sin(self.yaw), math.cos(self.yaw))
        return {"x": round(self.x, 4), "y": round(self.y, 4), "yaw": round(yaw, 4)}

    def _move(self, metres):
        self.x += metres * math.cos(self.yaw)
        self.y += metres * math.sin(self.yaw)

    def _turn(self, s, dt):
        """Segment s's vertical on by its gyro over dt (Rodrigues' rotation, seen from the turning body: the
        vertical turns the other way); the turn's yaw, rad (its component along the vertical)."""
        up, bias, gyro = self._up[s], self._bias[s], self.estimator.gyro[s]
        w0, w1, w2 = (gyro[0] - bias[0]) * dt, (gyro[1] - bias[1]) * dt, (gyro[2] - bias[2]) * dt
        angle = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        if angle < 1e-9:
            return 0.0
        k0, k1, k2 = w0 / angle, w1 / angle, w2 / angle
        u0, u1, u2 = up
        along = k0 * u0 + k1 * u1 + k2 * u2
        self._tumbled[s] += angle * math.sqrt(max(0.0, 1.0 - along * along))
        sin, cos = math.sin(angle), math.cos(angle)
        spin = (1.0 - cos) * along
        self._up[s] = (u0 * cos - sin * (k1 * u2 - k2 * u1) + spin * k0,
                       u1 * cos - sin * (k2 * u0 - k0 * u2) + spin * k1,
                       u2 * cos - sin * (k0 * u1 - k1 * u0) + spin * k2)
        return angle * along

    def _rest(self, dt):
        """At rest: learn the gyro biases and keep gravity's readings, to level the verticals by as it ends."""
        est = self.estimator
        self._rested = min(BIAS_TAU, self._rested + dt)
        share = dt / self._rested if self._rested > 0.0 else 1.0  # the mean of all rest, then of the last 2 s
        for s in ("a", "b"):
            bias, gyro = self._bias[s], est.gyro[s]
            for i in range(3):
                bias[i] += share * (gyro[i] - bias[i])
            self._tumbled[s] = 0.0
        self._gravity = {"a": tuple(est.acc["a"]), "b": tuple(est.acc["b"])}


def _vertical(acc):
    """The world's up in a segment's frame, from the gravity its accelerometer reads at rest (straight up
    if it reads too little to tell)."""
    n = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
    if n < MIN_ACC:
        return (0.0, 0.0, 1.0)
    return (acc[0] / n, acc[1] / n, acc[2] / n)
