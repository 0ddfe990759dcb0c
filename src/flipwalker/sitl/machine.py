"""MicroPython's `machine` module for one SITL board: Pin, PWM, I2C and WDT with the ESP32's limits.

Each class reports to its board (sitl.board.Board), which turns pin levels and duties into the twin's
servo targets and wheel duties, and answers I2C transactions from the chips on the bus. The limits are the
ESP32 port's (sitl/esp32.py, shared with the firmware tests' fake): GPIO numbers and input-only pins, 16 LEDC channels, PWM frequency and duty ranges, writes to
pins not set as outputs refused, a device that does not answer raising OSError(ENODEV), one watchdog that
cannot be stopped. A board that has reset or lost power drives nothing: its old objects write into the void.
"""

from flipwalker.sitl import esp32
from flipwalker.sitl.esp32 import DEEPSLEEP_RESET, HARD_RESET, PWRON_RESET, SOFT_RESET, WDT_RESET


class Pin(esp32.Pin):
    board = None  # set on each board's own subclass

    def _level(self):
        return self.board.levels.get(self.id, 0)

    def _drive(self, level):
        self.board.drive(self, level)


class PWM(esp32.PWM):
    board = None

    def _channels(self):
        return self.board.pwms

    def _written(self, what):
        self.board.output(self)

    def deinit(self):
        self.active, self._duty = False, 0
        self.board.output(self)  # the servo gets no more pulses, the wheel no more duty
        esp32.PWM.deinit(self)


class I2C(esp32.I2C):
    board = None

    def _pins(self):
        return getattr(self.scl, "id", self.scl), getattr(self.sda, "id", self.sda)

    def _device(self, address):
        return self.board.chip(self._pins(), address)

    def scan(self):
        return [a for a in range(0x08, 0x78) if self.board.chip(self._pins(), a, scanning=True) is not None]


class WDT:
    """One per board, timeout in ms, started at once and never stopped; the board resets when it starves."""

    board = None

    def __init__(self, id=0, timeout=5000):
        esp32.check_watchdog(id, timeout)
        self.timeout = timeout
        self.board.start_watchdog(self)

    def feed(self):
        self.board.feed(self)


def module(board):
    """A fresh `machine` module whose classes report to `board`."""
    import types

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
