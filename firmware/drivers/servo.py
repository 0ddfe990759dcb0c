"""DS3225 servo on a 50 Hz PWM pin: the angle maps linearly onto the pulse width over the servo's 270 degrees.

The servo has no position feedback, so `angle()` is an estimate that slews at the rated speed toward the
last command (flipwalker.gait.open_loop.ServoEstimate, which the twin reports too); the gait then waits about
as long as the real leg takes. Angles in radians.
"""

import math

import clock
from flipwalker.protocol import LEG_LIMIT_DEG
from flipwalker.gait.body import check_leg_angle
from flipwalker.gait.open_loop import ServoEstimate
from machine import PWM, Pin


class Servo:
    def __init__(self, pin, min_us=500, max_us=2500, span_deg=2 * LEG_LIMIT_DEG, limit_deg=LEG_LIMIT_DEG,
                 trim_deg=0.0, invert=False, speed_dps=400.0, freq=50):
        if not min_us < max_us or max_us * freq > 1000000:
            raise ValueError("servo pulse range %r..%r us does not fit a %d Hz period" % (min_us, max_us, freq))
        if limit_deg + abs(trim_deg) > span_deg / 2:
            raise ValueError("limit %r deg plus trim %r deg exceeds half the %r deg span"
                             % (limit_deg, trim_deg, span_deg))
        self.min_us, self.max_us, self.freq = min_us, max_us, freq
        self.us_per_rad = (max_us - min_us) / math.radians(span_deg)
        self.limit = math.radians(limit_deg)
        self.trim = math.radians(trim_deg)
        self.sign = -1 if invert else 1
        self.estimate = ServoEstimate(math.radians(speed_dps))  # no pulse until the first command: limp
        self._since = clock.ticks_ms()
        self.pwm = PWM(Pin(pin, Pin.OUT), freq=freq, duty_u16=0)

    def pulse_us(self, angle):
        """Pulse width for `angle` rad; ValueError beyond the limit (never clipped)."""
        check_leg_angle(angle, self.limit)
        middle = (self.min_us + self.max_us) / 2
        return middle + self.us_per_rad * (self.sign * angle + self.trim)

    def set(self, angle):
        """Command `angle` rad. The pulse is checked before the PWM is touched."""
        us = self.pulse_us(angle)
        self.estimate.command(angle, self._elapsed())
        self._since = clock.ticks_ms()
        self._pulse(us)

    def _pulse(self, us):
        self.pwm.duty_u16(int(us * self.freq * 65536 / 1000000 + 0.5))

    def _elapsed(self):
        return clock.ticks_diff(clock.ticks_ms(), self._since) / 1000  # ticks wrap; their differences do not

    def angle(self):
        """Estimated present angle, rad: slews from the previous estimate toward the target."""
        return self.estimate.angle(self._elapsed())

    def hold(self):
        """Keep the leg where it is now: the pulse of the estimated present angle (limp if never commanded)."""
        if self.estimate.target is None:
            return
        angle = max(-self.limit, min(self.limit, self.angle()))
        self.estimate.hold(angle)
        self._since = clock.ticks_ms()
        self._pulse(self.pulse_us(angle))
