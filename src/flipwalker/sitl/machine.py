"""MicroPython's `machine` module for one SITL board: Pin, PWM, I2C and WDT with the ESP32's limits.

Each class reports to its board (sitl.board.Board), which turns pin levels and duties into the twin's
servo targets and wheel duties, and answers I2C transactions from the chips on the bus. The limits are the
ESP32 port's: GPIO numbers and input-only pins, 16 LEDC channels, PWM frequency and duty ranges, writes to
pins not set as outputs refused, a device that does not answer raising OSError(ENODEV), one watchdog that
cannot be stopped. A board that has reset or lost power drives nothing: its old objects write into the void.
"""

import errno
import types

GPIOS = tuple(range(0, 20)) + (21, 22, 23, 25, 26, 27, 32, 33, 34, 35, 36, 37, 38, 39)
INPUT_ONLY = (34, 35, 36, 37, 38, 39)
PWM_CHANNELS = 16  # LEDC: 8 high-speed + 8 low-speed channels
PWRON_RESET, HARD_RESET, WDT_RESET, DEEPSLEEP_RESET, SOFT_RESET = 1, 2, 3, 4, 5  # machine.reset_cause()


class Pin:
    IN, OUT, OPEN_DRAIN = 1, 3, 7
    PULL_UP, PULL_DOWN = 2, 1
    board = None  # set on each board's own subclass

    def __init__(self, id, mode=-1, pull=-1, value=None):
        if id not in GPIOS:
            raise ValueError("invalid pin")
        self.id = id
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
            return self.board.levels.get(self.id, 0)
        if self.mode not in (Pin.OUT, Pin.OPEN_DRAIN):
            raise ValueError("GPIO%d is not an output: the write would do nothing on the board" % self.id)
        self.board.drive(self, 1 if value else 0)
        return None

    def __call__(self, value=None):
        return self.value(value)

    def on(self):
        self.value(1)

    def off(self):
        self.value(0)


class PWM:
    board = None

    def __init__(self, pin, freq=None, duty_u16=None, duty_ns=None):
        if not isinstance(pin, Pin):
            raise TypeError("PWM needs a Pin")
        if pin.id in INPUT_ONLY:
            raise ValueError("pin can only be input")
        if pin.id not in self.board.pwms and len(self.board.pwms) >= PWM_CHANNELS:
            raise ValueError("out of PWM channels")
        self.pin, self._freq, self._duty, self.active = pin, 5000, 0, True
        self.board.pwms[pin.id] = self
        if freq is not None:
            self.freq(freq)
        if duty_u16 is not None:
            self.duty_u16(duty_u16)
        if duty_ns is not None:
            self.duty_ns(duty_ns)

    def _check(self):
        if not self.active:
            raise OSError(errno.EIO, "PWM is deinitialised")

    def freq(self, value=None):
        if value is None:
            return self._freq
        if not isinstance(value, int) or not 1 <= value <= 40000000:
            raise ValueError("frequency must be from 1Hz to 40MHz")
        self._freq = value
        self.board.output(self)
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
        self.board.output(self)
        return None

    def duty_ns(self, value=None):
        period_ns = 1000000000 // self._freq
        if value is None:
            return self._duty * period_ns // 65536
        if not isinstance(value, int) or not 0 <= value <= period_ns:
            raise ValueError("duty_ns must be from 0 to %d" % period_ns)
        return self.duty_u16(min(65535, value * 65536 // period_ns))

    def high_us(self):
        """High time of one period, microseconds (what a servo decodes)."""
        return self._duty * 1000000 / self._freq / 65536

    def deinit(self):
        self.active = False
        self._duty = 0
        self.board.output(self)
        if self.board.pwms.get(self.pin.id) is self:
            del self.board.pwms[self.pin.id]


class I2C:
    board = None

    def __init__(self, id=0, scl=None, sda=None, freq=400000, timeout=50000):
        if id not in (0, 1):
            raise ValueError("I2C(%r) doesn't exist" % (id,))
        if not 1 <= freq <= 5000000:
            raise ValueError("bad frequency")
        self.id, self.freq = id, freq
        self.pins = (getattr(scl, "id", scl), getattr(sda, "id", sda))

    def _chip(self, address):
        chip = self.board.chip(self.pins, address)
        if chip is None:
            raise OSError(errno.ENODEV)  # no ACK: what the ESP32 port raises
        return chip

    def scan(self):
        return [a for a in range(0x08, 0x78) if self.board.chip(self.pins, a, scanning=True) is not None]

    def readfrom_mem(self, address, register, n):
        return self._chip(address).read(register, n)

    def readfrom_mem_into(self, address, register, buffer):
        buffer[:] = self.readfrom_mem(address, register, len(buffer))

    def writeto_mem(self, address, register, data):
        self._chip(address).write(register, bytes(data))


class WDT:
    """One per board, timeout in ms, started at once and never stopped; the board resets when it starves."""

    board = None

    def __init__(self, id=0, timeout=5000):
        if id != 0:
            raise ValueError("WDT(%r) doesn't exist" % (id,))
        if not isinstance(timeout, int) or isinstance(timeout, bool) or timeout < 1:
            raise ValueError("WDT timeout too short")
        self.timeout = timeout
        self.board.start_watchdog(self)

    def feed(self):
        self.board.feed(self)


def module(board):
    """A fresh `machine` module whose classes report to `board`."""
    m = types.ModuleType("machine")
    for cls in (Pin, PWM, I2C, WDT):
        setattr(m, cls.__name__, type(cls.__name__, (cls,), {"board": board}))
    m.PWRON_RESET, m.HARD_RESET, m.WDT_RESET, m.DEEPSLEEP_RESET, m.SOFT_RESET = (
        PWRON_RESET, HARD_RESET, WDT_RESET, DEEPSLEEP_RESET, SOFT_RESET)
    m.reset = board.reset
    m.reset_cause = lambda: board.cause
    m.freq = lambda hz=None: 240000000 if hz is None else None
    m.unique_id = lambda: b"\x24\x0a\xc4\x51\x17\x21"
    m.idle = lambda: None
    return m
