"""A kinematic stand-in for the robot's flips, for tests that need the real Sequencer to see flips happen.

Not physics (that is the MuJoCo twin's job): a rule of thumb with the gait's geometry. A segment lying
flat whose legs swing past PUSH_DEG into the ground turns over forward (pitch rate > 0) and lies face down,
stacked: the trailing one onto the leading one, as a step does; the leading one because its push vaults
the pair forward over its own front end, as in the twin (docs/paper-errata.md, backward flip-walking from
flat), so nothing ever turns backward from flat. The bottom segment of a stack whose legs swing past
-PUSH_DEG lifts the top one, which carries on turning the same way and lands flat beyond it; the top one's
own legs swung that far turn it back (a backward step off the stack). A turn takes FLIP_S; the IMUs read
gravity and the pitch rate of that motion. `weak=True` models servos too weak to flip: nothing ever turns;
`props=n` stops the first n flips from flat upright, as a stone on rough ground does, until the segment's
legs push again. `KinematicBody` is a Body over it for the sequencer and controller tests (the hardware
edge). MicroPython-safe.
"""

import math

from flipwalker.gait.body import Body, check_duty, check_leg_angle, check_segment

G = 9.81
PUSH_DEG = 100.0
FLIP_S = 0.5


class KinematicFlips:
    def __init__(self, weak=False, props=0):
        self.weak = weak
        self.props = props  # this many flips from flat stop upright, propped on an edge, until pushed again
        self.rearmed = False  # the propped segment's legs have folded since: the next push counts
        self.pitch = {"a": 0.0, "b": 0.0}  # 0 face up, +-pi face down
        self.front = "a"  # ground truth: the segment in front
        self.turning = None  # (segment, rate rad/s, target pitch) while a flip runs
        self.flips = 0

    def step(self, dt, legs):
        """Advance by dt with the legs at `legs` {'a': rad, 'b': rad}."""
        if self.turning:
            s, rate, target = self.turning
            self.pitch[s] += rate * dt
            if (self.pitch[s] - target) * rate >= 0:
                self.pitch[s] = target
                self.turning = None
                self.flips += abs(abs(target) - math.pi / 2) > 0.1  # stopping upright is no flip
                if abs(target) < 1e-9 or abs(abs(target) - 2 * math.pi) < 1e-9:  # landed flat beyond
                    self.pitch[s] = 0.0
                    self.front = s if rate > 0 else other(s)
            return
        if self.weak:
            return
        push = math.radians(PUSH_DEG)
        upright = [s for s in ("a", "b") if abs(abs(self.pitch[s]) - math.pi / 2) < 0.1]
        if upright:  # propped: a fresh push from its own legs (folded first) tips it on over
            s = upright[0]
            if legs[s] <= push:
                self.rearmed = True
            elif self.rearmed:
                rate = math.copysign(math.pi / FLIP_S, self.pitch[s])
                self.turning = (s, rate, math.copysign(math.pi, rate))
            return
        down = [s for s in ("a", "b") if abs(self.pitch[s]) > 1]
        if not down:  # flat: a segment pushing the ground turns over forward, whichever leads (docstring)
            for s in ("a", "b"):
                if legs[s] > push:
                    rate = math.pi / FLIP_S
                    self.turning = (s, rate, math.pi / 2 if self.props else math.pi)
                    self.props, self.rearmed = max(0, self.props - 1), False
                    return
        else:  # stacked: the bottom segment's legs send the top one on over to the front (pitch rate > 0),
            top = down[0]  # its own legs, swung toward the bottom one, turn it back (pitch rate < 0)
            for pusher, sign in ((other(top), 1.0), (top, -1.0)):
                if legs[pusher] < -push:
                    self.turning = (top, sign * math.pi / FLIP_S, self.pitch[top] + sign * math.pi)
                    return

    def imu(self, segment):
        """(acc, gyro) in the segment frame: gravity as specific force, the pitch rate about y (a turn by p
        about +y tips the specific force to x = -g sin p, as a real accelerometer reads it)."""
        p = self.pitch[segment]
        rate = self.turning[1] if self.turning and self.turning[0] == segment else 0.0
        return (-G * math.sin(p), 0.0, G * math.cos(p)), (0.0, rate, 0.0)


def other(segment):
    return "b" if segment == "a" else "a"


class KinematicBody(Body):
    """Legs slew toward their targets at a servo's speed (or stick at `blocked` {segment: rad}), the wheels
    take their duty at once, the clock moves only when the test says; segments flip by the rule above and
    the IMUs read that. Logs every actuator command."""

    SPEED = math.radians(400)  # rad/s, a DS3225 at 5 V

    def __init__(self, volts=3.9, weak=False, blocked=None, props=0):
        self.flips = KinematicFlips(weak, props)
        self.t = 0.0
        self.target = {"a": 0.0, "b": 0.0}
        self.angle = {"a": 0.0, "b": 0.0}
        self.duty = (0.0, 0.0)
        self.volts = volts
        self.blocked = blocked or {}
        self.log = []

    def advance(self, dt):
        self.t += dt
        for s in self.angle:
            gap = self.target[s] - self.angle[s]
            step = self.SPEED * dt
            new = self.target[s] if abs(gap) <= step else self.angle[s] + math.copysign(step, gap)
            stop = self.blocked.get(s)
            self.angle[s] = stop if stop is not None and abs(new) > abs(stop) else new
        self.flips.step(dt, self.angle)

    def now(self):
        return self.t

    def set_leg(self, segment, angle):
        check_segment(segment)
        check_leg_angle(angle, self.leg_limit)
        self.target[segment] = angle
        self.log.append(("leg", segment, angle))

    def leg_angle(self, segment):
        return self.angle[segment]

    def set_wheels(self, left, right):
        check_duty(left)
        check_duty(right)
        self.duty = (left, right)
        self.log.append(("wheels", left, right))

    def wheel_speeds(self):
        return self.duty[0] * 15.0, self.duty[1] * 15.0

    def imu(self, segment):
        return self.flips.imu(segment)

    def battery(self):
        return self.volts, 0.4
