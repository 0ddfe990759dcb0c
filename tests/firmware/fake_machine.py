"""A fake of MicroPython's `machine` module for an ESP32, installed as `machine` only by the tests.

It models the limits the real parts enforce, so a driver that would misuse the hardware fails here:
GPIO numbers and input-only pins, PWM frequency and duty ranges, writes to pins not set as outputs,
I2C devices that answer only at their address (else OSError ENODEV, as the ESP32 port raises), and the
INA226 and MPU-6050 register maps: SITL's own (flipwalker.sitl.chips), set by the tests instead of the
twin. MicroPython-safe: the same file runs in the MicroPython tests (which mount flipwalker/sitl too).
"""

from flipwalker.sitl import esp32
from flipwalker.sitl.chips import INA226, MPU6050
from flipwalker.sitl.esp32 import DEEPSLEEP_RESET, HARD_RESET, PWRON_RESET, SOFT_RESET, WDT_RESET  # noqa: F401

pwms = {}  # GPIO -> the PWM driving it, for the tests to inspect
devices = {}  # I2C address -> chip model on the bus
watchdogs = []  # the WDT, once started (the ESP32 has one task watchdog; it cannot be stopped)
ticks = [None]  # the board's millisecond clock for the WDT: a function the tests install (fw_support.board)
cause = [PWRON_RESET]  # what reset_cause() answers: a test sets it to boot the board after another reset


def reset():
    """Power-cycle the fake board: no PWM, nothing on the bus, no watchdog."""
    pwms.clear()
    devices.clear()
    del watchdogs[:]
    cause[0] = PWRON_RESET


def reset_cause():
    return cause[0]


class WDT:
    """machine.WDT as the ESP32 port has it: one per board, timeout in ms (>= 1), started at once and never
    stopped; feed() restarts its count. expired() says whether the board would have reset by now."""

    def __init__(self, id=0, timeout=5000):
        esp32.check_watchdog(id, timeout)
        if watchdogs:  # the port reconfigures the one task watchdog; the fake refuses a second owner
            raise OSError(16)  # EBUSY (MicroPython's errno has no name for it)
        self.timeout = timeout
        self.feeds = 0
        self.fed_at = ticks[0]()
        self.late = 0  # the longest gap between feeds so far, ms
        watchdogs.append(self)

    def feed(self):
        now = ticks[0]()
        self.late = max(self.late, now - self.fed_at)
        self.fed_at = now
        self.feeds += 1

    def expired(self):
        return self.late > self.timeout or ticks[0]() - self.fed_at > self.timeout


class Pin(esp32.Pin):
    def __init__(self, id, mode=-1, pull=-1, value=None):
        self._value = 0
        esp32.Pin.__init__(self, id, mode, pull, value)

    def _level(self):
        return self._value

    def _drive(self, level):
        self._value = level


class PWM(esp32.PWM):
    def __init__(self, pin, freq=None, duty_u16=None, duty_ns=None):
        self.history = []  # every duty_u16 written, for the tests
        esp32.PWM.__init__(self, pin, freq, duty_u16, duty_ns)

    def _channels(self):
        return pwms

    def _written(self, what):
        if what == "duty":
            self.history.append(self._duty)


class I2C(esp32.I2C):
    def _device(self, address):
        return devices.get(address)

    def scan(self):
        return sorted(devices)


def _never():
    return 0.0  # the chips' clock stands still here: a conversion happens when a test sets a new value


class INA226Chip(INA226):
    """flipwalker.sitl.chips.INA226 on a cell the test sets with measure(volts, amps)."""

    def __init__(self, shunt_ohms=0.01):
        self.reading = (0.0, 0.0)
        INA226.__init__(self, lambda: self.reading, _never, shunt_ohms)

    def measure(self, volts, amps):
        self.reading = (volts, amps)
        self.invalidate()


class MPU6050Chip(MPU6050):
    """flipwalker.sitl.chips.MPU6050 sensing what the test sets with move(acc m/s^2, gyro rad/s), in its axes."""

    def __init__(self):
        self.acc, self.gyro = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        MPU6050.__init__(self, lambda: (self.acc, self.gyro), _never)

    def move(self, acc, gyro):
        self.acc, self.gyro = tuple(acc), tuple(gyro)
        self.invalidate()
