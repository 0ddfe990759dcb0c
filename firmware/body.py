"""The robot's Body: gait.body.Body over the servo, motor, INA226 and IMU drivers, so the same sequencer
and controller that drive the MuJoCo twin drive the ESP32.
"""

import clock
from flipwalker.gait.body import Body, check_duty, check_leg_angle, check_segment
from flipwalker.gait.open_loop import wheel_speed


class RobotBody(Body):
    def __init__(self, servos, left, right, power, imus=None, wheel_rad_s=17.45):
        self.servos, self.left, self.right, self.power = servos, left, right, power
        self.imus = imus or {}
        self.wheel_rad_s = wheel_rad_s
        self.leg_limit = min(servos[s].limit for s in servos)
        self._t = 0.0
        self._last = clock.ticks_ms()

    def now(self):
        ms = clock.ticks_ms()
        self._t += clock.ticks_diff(ms, self._last) / 1000  # ticks wrap; their differences do not
        self._last = ms
        return self._t

    def set_leg(self, segment, angle):
        check_segment(segment)
        check_leg_angle(angle, self.leg_limit)
        self.servos[segment].set(angle)

    def leg_angle(self, segment):
        check_segment(segment)
        return self.servos[segment].angle()

    def set_wheels(self, left, right):
        check_duty(left)
        check_duty(right)
        self.left.set(left)
        self.right.set(right)

    def wheel_speeds(self):
        """Open-loop estimate from the duties: the gearmotors have no encoders."""
        return wheel_speed(self.left.duty, self.wheel_rad_s), wheel_speed(self.right.duty, self.wheel_rad_s)

    def imu(self, segment):
        check_segment(segment)
        if segment not in self.imus:
            raise OSError("no IMU on segment %s" % segment)
        return self.imus[segment].read()

    def battery(self):
        return self.power.volts(), self.power.amps()

    def safe(self):
        """Wheels at 0 and servos holding where they are, straight at the PWM (no check that could refuse,
        nothing that reads a sensor): the one state every exit path and every loop fault leaves."""
        for motor in (self.left, self.right):
            try:
                motor.pwm.duty_u16(0)
                motor.duty = 0.0
            except Exception:  # a deinitialised channel drives nothing
                pass
        for segment in self.servos:
            try:
                self.servos[segment].hold()
            except Exception:
                pass


def from_config(config):
    """Build the drivers and the body from a config.load() dict."""
    from machine import I2C, Pin

    from drivers.ina226 import INA226
    from drivers.motor import Motor
    from drivers.mpu6050 import MPU6050
    from drivers.servo import Servo

    bus = config["i2c"]
    i2c = I2C(bus["id"], scl=Pin(bus["scl"]), sda=Pin(bus["sda"]), freq=bus["freq"])
    servos = {}
    for segment in ("a", "b"):
        servos[segment] = Servo(**config["servos"][segment])
    motors = config["motors"]
    imus = {}
    for segment in config["imu"]:
        imus[segment] = MPU6050(i2c, **config["imu"][segment])
    return RobotBody(servos, Motor(**motors["left"]), Motor(**motors["right"]), INA226(i2c, **config["ina226"]),
                     imus, config["wheel_rad_s"])
