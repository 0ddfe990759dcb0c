"""Shared set-up of the firmware tests: a fake board with its chips, a fake clock, small assertions.

MicroPython-safe and pytest-free, so the same tests run on CPython and in MicroPython (tests/micropython).
"""

import os

import clock
import config
import fake_machine
import fake_network
from body import from_config

TOKEN = "test-token-0123"
WIFI = {"mode": "ap", "ssid": "flipwalker", "password": "ap-passphrase-1", "timeout_s": 15,
        "ap_password": "ap-passphrase-1"}
HOST = "192.168.4.1"  # what a browser on the robot's own network sends as Host
REAL_CLOCK = (clock.ticks_ms, clock.ticks_diff, clock.sleep_ms)
AUTH = {"Authorization": "Bearer " + TOKEN}


def _panel():
    """The bundled panel (MicroPython: the bundle's panel/ in the working folder), else the source one."""
    try:
        os.stat("panel/index.html")
        return "panel"
    except OSError:
        here = __file__.rsplit("/", 1)[0]
        return here + "/../../src/flipwalker/panel"


PANEL = _panel()


class FakeClock:
    """Milliseconds that pass only when a test says so."""

    def __init__(self):
        self.ms = 0

    def ticks_ms(self):
        return self.ms

    def ticks_diff(self, new, old):
        return new - old

    def advance(self, seconds):
        self.ms += int(round(seconds * 1000))

    def sleep_ms(self, ms):
        self.ms += ms


def settings(**changes):
    """config.load()'s result for a board with the default wiring and `changes` applied."""
    out = {}
    for key in config.DEFAULTS:
        value = config.DEFAULTS[key]
        out[key] = dict(value) if isinstance(value, dict) else value
    out["token"] = TOKEN
    out["wifi"] = dict(WIFI)
    for key in changes:
        out[key] = changes[key]
    return out


def board(volts=3.9, amps=0.35, imus=(0x68, 0x69), real_time=False):
    """Power-cycle the fake board with an INA226 reading the cell and the MPU-6050s; install a fake clock
    (or the real one: real_time=True)."""
    fake_machine.reset()
    fake_network.interfaces.clear()  # the radio powers up off
    fake = FakeClock()
    clock.ticks_ms, clock.ticks_diff, clock.sleep_ms = (
        REAL_CLOCK if real_time else (fake.ticks_ms, fake.ticks_diff, fake.sleep_ms))
    fake_machine.ticks[0] = clock.ticks_ms
    ina = fake_machine.INA226Chip()
    ina.measure(volts, amps)
    fake_machine.devices[0x40] = ina
    for address in imus:
        chip = fake_machine.MPU6050Chip()
        chip.move((0.0, 0.0, 9.80665), (0.0, 0.0, 0.0))
        fake_machine.devices[address] = chip
    return fake, ina


def robot(volts=3.9, **changes):
    """(body, fake clock, INA226 chip) built by the firmware's own from_config over the fake board."""
    fake, ina = board(volts)
    return from_config(settings(**changes)), fake, ina


def servo_pwm(segment, cfg=None):
    return fake_machine.pwms[(cfg or config.DEFAULTS)["servos"][segment]["pin"]]


def raises(kind, fn, *args, **kwargs):
    """Assert that fn(*args, **kwargs) raises `kind`; return the exception."""
    try:
        fn(*args, **kwargs)
    except kind as error:
        return error
    raise AssertionError("%s did not raise %s" % (getattr(fn, "__name__", fn), kind.__name__))


def scratch(name):
    """A path for a scratch file: the system's temporary folder (MicroPython's in-memory /tmp)."""
    try:
        import tempfile
        folder = tempfile.gettempdir()
    except ImportError:
        folder = "/tmp"
    return folder + "/" + name


def close(a, b, tol):
    return abs(a - b) <= tol
