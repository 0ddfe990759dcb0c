"""`machine` and the clock for MicroPython's WebAssembly port, forwarded over run.mjs's --pipe to a SITL board
on the twin (pipe_board.py): each Pin, PWM and I2C is a handle on the board's own object, so the drivers
drive its pins and read its chips' registers, and a sleep is what moves the twin. MicroPython-safe."""

import json

import js


def ask(*request):
    """One request to the board; its answer, or the exception the board's object raised there."""
    reply = json.loads(js.board(json.dumps(request)))
    if "error" in reply:
        raise (OSError if reply["kind"] == "OSError" else ValueError)(*reply["error"])
    return reply.get("value")


def _plain(value):
    """A value as JSON carries it: a handle for a remote object, a list for bytes."""
    if isinstance(value, _Remote):
        return {"handle": value.handle}
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    return value


class _Remote:
    def __init__(self, *args, **kwargs):
        given = {}
        for key in kwargs:
            given[key] = _plain(kwargs[key])
        self.handle = ask("new", type(self).__name__, [_plain(a) for a in args], given)

    def _call(self, name, *args):
        return ask("call", self.handle, name, [_plain(a) for a in args])


class Pin(_Remote):
    IN, OUT, OPEN_DRAIN = 1, 3, 7
    PULL_UP, PULL_DOWN = 2, 1

    def value(self, value=None):
        return self._call("value") if value is None else self._call("value", value)


class PWM(_Remote):
    def freq(self, value=None):
        return self._call("freq") if value is None else self._call("freq", value)

    def duty_u16(self, value=None):
        return self._call("duty_u16") if value is None else self._call("duty_u16", value)

    def deinit(self):
        self._call("deinit")


class I2C(_Remote):
    def scan(self):
        return self._call("scan")

    def readfrom_mem(self, address, register, n):
        return bytes(self._call("readfrom_mem", address, register, n))

    def writeto_mem(self, address, register, data):
        self._call("writeto_mem", address, register, data)


def ticks_ms():
    return ask("ticks_ms")


def sleep_ms(ms):
    ask("sleep_ms", ms)
