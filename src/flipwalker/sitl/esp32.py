"""The ESP32 MicroPython port's limits on its pins, PWM, I2C, watchdog and Wi-Fi interfaces, written once for
both fakes of them: SITL's `machine` and `network` (sitl/machine.py, sitl/radio.py: backed by the twin) and
the firmware tests' (tests/firmware/fake_machine.py, fake_network.py: backed by the test). A driver that
misuses the hardware fails in both the same way. Each subclass says where a level, a duty or a byte goes
(the hooks below the limits). MicroPython-safe: the firmware tests run inside MicroPython too.
"""

import errno

GPIOS = tuple(range(0, 20)) + (21, 22, 23, 25, 26, 27, 32, 33, 34, 35, 36, 37, 38, 39)
INPUT_ONLY = (34, 35, 36, 37, 38, 39)
PWM_CHANNELS = 16  # LEDC: 8 high-speed + 8 low-speed channels
PWRON_RESET, HARD_RESET, WDT_RESET, DEEPSLEEP_RESET, SOFT_RESET = 1, 2, 3, 4, 5  # machine.reset_cause()
STA_IF, AP_IF = 0, 1  # network's interface ids


class Pin:
    IN, OUT, OPEN_DRAIN = 1, 3, 7
    PULL_UP, PULL_DOWN = 2, 1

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
            return self._level()
        if self.mode not in (Pin.OUT, Pin.OPEN_DRAIN):
            raise ValueError("GPIO%d is not an output: the write would do nothing on the board" % self.id)
        self._drive(1 if value else 0)
        return None

    def __call__(self, value=None):
        return self.value(value)

    def on(self):
        self.value(1)

    def off(self):
        self.value(0)

    def _level(self):  # the pin's level as read back
        raise NotImplementedError

    def _drive(self, level):  # an output's new level
        raise NotImplementedError


class PWM:
    """LEDC PWM on a pin: its channels, frequency and duty ranges; _channels() is the board's {GPIO: PWM}
    and _written(what) hears each change ('freq' or 'duty')."""

    def __init__(self, pin, freq=None, duty_u16=None, duty_ns=None):
        if not isinstance(pin, Pin):
            raise TypeError("PWM needs a Pin")
        if pin.id in INPUT_ONLY:
            raise ValueError("pin can only be input")
        channels = self._channels()
        if pin.id not in channels and len(channels) >= PWM_CHANNELS:
            raise ValueError("out of PWM channels")
        self.pin, self._freq, self._duty, self.active = pin, 5000, 0, True
        channels[pin.id] = self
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
        self._written("freq")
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
        self._written("duty")
        return None

    def duty_ns(self, value=None):
        period_ns = 1000000000 // self._freq
        if value is None:
            return self._duty * period_ns // 65536
        if not isinstance(value, int) or not 0 <= value <= period_ns:
            raise ValueError("duty_ns must be from 0 to %d" % period_ns)
        return self.duty_u16(min(65535, value * 65536 // period_ns))

    def high_us(self, duty=None):
        """High time of one period for `duty` (default: the present one), microseconds: what a servo decodes."""
        return (self._duty if duty is None else duty) * 1000000 / self._freq / 65536

    def deinit(self):
        self.active = False
        if self._channels().get(self.pin.id) is self:
            del self._channels()[self.pin.id]

    def _channels(self):
        raise NotImplementedError

    def _written(self, what):
        raise NotImplementedError


class I2C:
    """A bus: its id and frequency; _device(address) is the chip that answers there (None: no ACK)."""

    def __init__(self, id=0, scl=None, sda=None, freq=400000, timeout=50000):
        if id not in (0, 1):
            raise ValueError("I2C(%r) doesn't exist" % (id,))
        if not 1 <= freq <= 5000000:
            raise ValueError("bad frequency")
        self.id, self.scl, self.sda, self.freq = id, scl, sda, freq

    def _chip(self, address):
        chip = self._device(address)
        if chip is None:
            raise OSError(errno.ENODEV)  # no ACK: what the ESP32 port raises
        return chip

    def readfrom_mem(self, address, register, n):
        return self._chip(address).read(register, n)

    def readfrom_mem_into(self, address, register, buffer):
        buffer[:] = self.readfrom_mem(address, register, len(buffer))

    def writeto_mem(self, address, register, data):
        self._chip(address).write(register, bytes(data))

    def _device(self, address):
        raise NotImplementedError


def check_watchdog(id, timeout):
    """machine.WDT's arguments as the port checks them: one watchdog (id 0), a timeout of at least 1 ms."""
    if id != 0:
        raise ValueError("WDT(%r) doesn't exist" % (id,))
    if not isinstance(timeout, int) or isinstance(timeout, bool) or timeout < 1:
        raise ValueError("WDT timeout too short")


class WLAN:
    """network.WLAN's interface state: on or off, the network it joined (None), its config."""

    def __init__(self, interface=STA_IF):
        if interface not in (STA_IF, AP_IF):
            raise ValueError("invalid WLAN interface identifier")
        self.interface, self.on, self.joined, self.settings = interface, False, None, {}

    def active(self, on=None):
        if on is None:
            return self.on
        self.on = bool(on)
        if not self.on:
            self.joined = None
        return None

    def isconnected(self):
        return self.joined is not None

    def _joining(self):
        """Refuse a join the port refuses: only an active station interface joins."""
        if not self.on or self.interface != STA_IF:
            raise OSError("STA must be active")
