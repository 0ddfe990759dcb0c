"""What a body without feedback reports: the robot's open-loop estimates, in one place for both bodies.

The DS3225 servo reports nothing, so the firmware estimates its leg angle from the commands it gave: the leg
slews from where it was estimated to be toward the last target at the servo's rated speed (`ServoEstimate`).
The TT gearmotors have no encoders, so a wheel's speed is its duty times the no-load speed (`wheel_speed`).
`firmware/drivers/servo.py` and `firmware/body.py` report these; so does the Twin with its default
`sensing="robot"`, so that the gait meets in the twin what it meets on the robot. MicroPython-safe. SI units.
"""

import math


class ServoEstimate:
    """The leg angle of one servo without position feedback. Time is the caller's: every call gives the
    seconds `elapsed` since the last command (the firmware counts them in wrapping ms ticks, the twin in its
    body clock). Before the first command the leg is taken as folded (0)."""

    def __init__(self, speed):
        if not speed > 0:
            raise ValueError("servo speed must be > 0 rad/s, got %r" % (speed,))
        self.speed = speed  # rad/s
        self.start = 0.0  # rad: the estimate when the last command was given
        self.target = None  # rad: the last command, None before the first

    def angle(self, elapsed):
        """Estimated angle `elapsed` s after the last command, rad."""
        if self.target is None:
            return 0.0
        moved = self.speed * elapsed
        gap = self.target - self.start
        return self.target if abs(gap) <= moved else self.start + math.copysign(moved, gap)

    def command(self, target, elapsed):
        """A new target, `elapsed` s after the previous command: the slew starts from the estimate now."""
        self.start = self.angle(elapsed)
        self.target = float(target)

    def hold(self, angle):
        """The leg is told to stay at `angle` (a command that needs no slew)."""
        self.start = self.target = float(angle)

    def reset(self):
        """Back to before the first command (legs folded, nothing commanded)."""
        self.start, self.target = 0.0, None


def wheel_speed(duty, no_load_speed):
    """A wheel's speed without an encoder, rad/s: its duty in [-1, 1] times the motor's no-load speed."""
    return duty * no_load_speed
