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
turn is about a level axis and no yaw, and its vertical blurs). A segment's vertical is its attitude, its
gyro integrated in 3-D and levelled by its accelerometer whenever the robot rests, not the accelerometer
itself, which a drive's shaking and a flip's swing move about. At rest the readings feed the biases, and
the robot is not turning. x forward and y left of where it started, yaw counter-clockwise from there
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
        self._attitude = {"a": None, "b": None}  # body -> world rotation, rows (levelled at the first rest):
        # the third row is the world's vertical in the body frame
        self._tumbled = {"a": 0.0, "b": 0.0}  # rad turned about level axes since the last rest
        self._rested = 0.0  # s of rest the bias is the mean of (at most BIAS_TAU)
        self._duty = 0.0  # the wheels' mean duty, signed
        self._turning = False  # the wheels are commanded at all (a turn has zero mean duty)
        self._last = None

    def reset(self):
        """Here is the origin, heading 0; the gyro biases are kept."""
        self.x = self.y = self.yaw = 0.0
        self._attitude = {"a": None, "b": None}

    def wheels(self, left, right):
        self._duty, self._turning = 0.5 * (left + right), left != 0.0 or right != 0.0

    def flipped(self, forward):
        self._move((1.0 if forward else -1.0) * self.settings["cycle_advance"] / 4.0)

    def update(self):
        """Integrate since the last call, from the estimator's readings of this tick."""
        est = self.estimator
        now = est.body.now()
        dt = 0.0 if self._last is None else max(0.0, now - self._last)
        self._last = now
        if not self._turning and est.pose in ("flat", "stacked") and est.still["a"] and est.still["b"]:
            self._rest(dt)
            return
        yaws = {s: self._turn(s, dt) for s in ("a", "b") if self._attitude[s] is not None}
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
        """Segment s's attitude on by its gyro over dt (Rodrigues' rotation of the body frame); the turn's
        yaw, rad (its component along the vertical)."""
        r, bias, gyro = self._attitude[s], self._bias[s], self.estimator.gyro[s]
        w = [(gyro[i] - bias[i]) * dt for i in range(3)]
        angle = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        if angle < 1e-9:
            return 0.0
        k = [w[i] / angle for i in range(3)]
        up = r[2]
        along = k[0] * up[0] + k[1] * up[1] + k[2] * up[2]
        level = abs(along)
        self._tumbled[s] += angle * math.sqrt(max(0.0, 1.0 - level * level))
        sin, cos = math.sin(angle), 1.0 - math.cos(angle)
        turn = [[cos * (k[i] * k[j]) + (1.0 - cos if i == j else 0.0) for j in range(3)] for i in range(3)]
        for i, j, m in ((1, 2, 0), (2, 0, 1), (0, 1, 2)):  # + sin [k]x
            turn[i][j] -= sin * k[m]
            turn[j][i] += sin * k[m]
        self._attitude[s] = [[sum(r[i][m] * turn[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
        return angle * along

    def _rest(self, dt):
        """At rest: learn the gyro biases and level both attitudes by gravity."""
        est = self.estimator
        self._rested = min(BIAS_TAU, self._rested + dt)
        share = dt / self._rested if self._rested > 0.0 else 1.0  # the mean of all rest, then of the last 2 s
        for s in ("a", "b"):
            bias, gyro = self._bias[s], est.gyro[s]
            for i in range(3):
                bias[i] += share * (gyro[i] - bias[i])
            self._attitude[s] = _levelled(est.acc[s])
            self._tumbled[s] = 0.0


def _levelled(acc):
    """An attitude (rows: the world's x, y, z in the body frame) whose vertical is the gravity `acc` reads
    (its heading is the body's x: only the vertical is used)."""
    n = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
    if n < MIN_ACC:
        n, acc = 1.0, (0.0, 0.0, 1.0)
    z = [acc[i] / n for i in range(3)]
    x = [(1.0 if i == 0 else 0.0) - z[0] * z[i] for i in range(3)]  # the body's x, levelled
    m = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) or 1.0
    x = [v / m for v in x]
    return [x, [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]], z]
