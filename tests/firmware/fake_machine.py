"""A fake of MicroPython's `machine` module for an ESP32, installed as `machine` only by the tests.

It models the limits the real parts enforce, so a driver that would misuse the hardware fails here:
GPIO numbers and input-only pins, PWM frequency and duty ranges, writes to pins not set as outputs,
I2C devices that answer only at their address (else OSError ENODEV, as the ESP32 port raises), and the
INA226 and MPU-6050 register maps: SITL's own (flipwalker.sitl.chips), set by the tests instead of the
twin. MicroPython-safe: the same file runs in the MicroPython tests (which mount flipwalker/sitl too).
"""

import errno

from flipwalker.sitl.chips import INA226, MPU6050

GPIOS = tuple(range(0, 20)) + (21, 22, 23, 25, 26, 27, 32, 33, 34, 35, 36, 37, 38, 39)
INPUT_ONLY = (34, 35, 36, 37, 38, 39)
PWM_CHANNELS = 16  # LEDC: 8 high-speed + 8 low-speed channels
PWRON_RESET, HARD_RESET, WDT_RESET, DEEPSLEEP_RESET, SOFT_RESET = 1, 2, 3, 4, 5  # the ESP32 port's values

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
        if id != 0:
            raise ValueError("WDT(%r) doesn't exist" % (id,))
        if not isinstance(timeout, int) or isinstance(timeout, bool) or timeout < 1:
            raise ValueError("WDT timeout too short")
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


class Pin:
    IN, OUT, OPEN_DRAIN = 1, 3, 7
    PULL_UP, PULL_DOWN = 2, 1

    def __init__(self, id, mode=-1, pull=-1, value=None):
        if id not in GPIOS:
            raise ValueError("invalid pin")
        self.id = id
        self._value = 0
        self.mode = None
        self.init(mode, pull, value)

    def init(self, mode=-1, pull=-1, value=None):
        if mode != -1:
            if mode in (Pin.OUT, Pin.OPEN_DRAIN) and self.id in INPUT_ONLY:
                raise ValueError("pin can only be input")
            self.mode = mode
        if value is not None:
            self.value(value)

    def value(self, value=None):
        if value is None:
            return self._value
        if self.mode not in (Pin.OUT, Pin.OPEN_DRAIN):
            raise ValueError("GPIO%d is not an output: the write would do nothing on the board" % self.id)
        self._value = 1 if value else 0
        return None

    def __call__(self, value=None):
        return self.value(value)


class PWM:
    def __init__(self, pin, freq=None, duty_u16=None, duty_ns=None):
        if not isinstance(pin, Pin):
            raise TypeError("PWM needs a Pin")
        if pin.id in INPUT_ONLY:
            raise ValueError("pin can only be input")
        if pin.id not in pwms and len(pwms) >= PWM_CHANNELS:
            raise ValueError("out of PWM channels")
        self.pin = pin
        self._freq = 5000
        self._duty = 0
        self.history = []  # every duty_u16 written, for the tests
        self.active = True
        if freq is not None:
            self.freq(freq)
        if duty_u16 is not None:
            self.duty_u16(duty_u16)
        if duty_ns is not None:
            self.duty_ns(duty_ns)
        pwms[pin.id] = self

    def _check(self):
        if not self.active:
            raise OSError(errno.EIO, "PWM is deinitialised")

    def freq(self, value=None):
        if value is None:
            return self._freq
        if not isinstance(value, int) or not 1 <= value <= 40000000:
            raise ValueError("frequency must be from 1Hz to 40MHz")
        self._freq = value
        return None

    def duty_u16(self, value=None):
        self._check()
        if value is None:
            return self._duty
        if not isinstance(value, int) or isinstance(value, bool):
            raise TypeError("can't convert %s to int" % type(value).__name__)
        if not 0 <= value <= 65535:
            raise ValueError("duty_u16 must be from 0 to 65535")
        self._duty = value
        self.history.append(value)
        return None

    def duty_ns(self, value=None):
        period_ns = 1000000000 // self._freq
        if value is None:
            return self._duty * period_ns // 65536
        if not isinstance(value, int) or not 0 <= value <= period_ns:
            raise ValueError("duty_ns must be from 0 to %d" % period_ns)
        return self.duty_u16(min(65535, value * 65536 // period_ns))

    def pulse_us(self, duty=None):
        """High time of one period for `duty` (default: the present one), microseconds."""
        return (self._duty if duty is None else duty) * 1000000 / self._freq / 65536

    def deinit(self):
        self.active = False
        pwms.pop(self.pin.id, None)


class I2C:
    def __init__(self, id=0, scl=None, sda=None, freq=400000):
        if id not in (0, 1):
            raise ValueError("I2C(%r) doesn't exist" % (id,))
        if not 1 <= freq <= 5000000:
            raise ValueError("bad frequency")
        self.id, self.scl, self.sda, self.freq = id, scl, sda, freq

    def _chip(self, address):
        if address not in devices:
            raise OSError(errno.ENODEV)
        return devices[address]

    def scan(self):
        return sorted(devices)

    def readfrom_mem(self, address, register, n):
        return self._chip(address).read(register, n)

    def writeto_mem(self, address, register, data):
        self._chip(address).write(register, bytes(data))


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
