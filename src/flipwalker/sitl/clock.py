"""The board's clock is the twin's: MicroPython's `time` for the firmware, and how the twin's time moves.

`time.ticks_ms`/`ticks_us` count from the board's boot on the twin's clock and wrap as the ESP32 port's do
(2**30); `ticks_diff`/`ticks_add` are MicroPython's. Whenever the firmware waits (its event loop idle, or a
blocking `sleep_ms`), BoardClock.wait moves the twin on: in lockstep at once, by exactly the wait (whole
physics steps), so a run depends on nothing but its inputs; in real time as the wall clock passes, times
`speed`. Code runs in no time on this clock: the physics never moves inside a tick.
"""

import math
import time as host_time
import types

TICKS_PERIOD = 1 << 30  # MicroPython's ticks wrap here on the ESP32 (its small-int range)
LAG_S = 0.25  # real time: the twin this far behind the wall clock gives up catching up (a slip)


def ticks_diff(new, old):
    half = TICKS_PERIOD // 2
    return ((new - old + half) & (TICKS_PERIOD - 1)) - half


def ticks_add(ticks, delta):
    return (ticks + delta) & (TICKS_PERIOD - 1)


class BoardClock:
    """The twin's time as the board sees it, and the pacing: lockstep, or real time at `speed`."""

    def __init__(self, twin, lockstep=True, speed=1.0):
        if not speed > 0:
            raise ValueError("speed must be above 0, got %r" % (speed,))
        self.twin, self.lockstep, self.speed = twin, lockstep, speed
        self.dt = twin.timestep
        self.boot_at = twin.now()
        self.listeners = []  # called after the twin moved on (the board's watchdog)
        self.slips = 0  # real time: how often the twin fell LAG_S behind the wall clock
        self._anchor = None

    def now(self):
        return self.twin.now()

    def boot(self):
        """The board (re)starts: its ticks count from here."""
        self.boot_at = self.twin.now()

    def us(self):
        """Microseconds since boot (rounded first: float sums of the physics' steps never lose one)."""
        return int(round((self.twin.now() - self.boot_at) * 1e6))

    def advance_to(self, t):
        """Step the twin until its time reaches `t` (whole steps); tell the listeners."""
        n = math.ceil((t - self.twin.now()) / self.dt - 1e-6)
        if n > 0:
            self.twin.step(n)
            for listener in self.listeners:
                listener()

    def wait(self, seconds, io=None):
        """The board waits `seconds` (None: for I/O only); io(timeout) waits on its sockets meanwhile and
        returns what came (lockstep passes io only while it must not move). Returns io's events, or []."""
        if self.lockstep:
            if seconds is None:
                return io(None) if io is not None else []
            self._anchor = None
            self.advance_to(self.twin.now() + seconds)
            return []
        return self._paced(seconds, io)

    def _paced(self, seconds, io):
        wall = host_time.perf_counter()
        if self._anchor is None or self.twin.now() < self._anchor[1] + self.speed * (wall - self._anchor[0]) - LAG_S:
            if self._anchor is not None:
                self.slips += 1
            self._anchor = (wall, self.twin.now())
        wall0, sim0 = self._anchor
        target = None if seconds is None else self.twin.now() + seconds
        left = None if target is None else max(0.0, wall0 + (target - sim0) / self.speed - wall)
        if io is not None:
            events = io(left)
        else:
            events = []
            host_time.sleep(left or 0.0)
        due = sim0 + self.speed * (host_time.perf_counter() - wall0)
        if target is None or events:  # woken by I/O: the twin catches up with the wall clock, no further
            due = due if target is None else min(due, target)
        else:  # the wait is over: its timer is due now
            due = target
        self.advance_to(due)
        return events

    def sleep(self, seconds):
        """A blocking sleep in the firmware: the board does nothing else meanwhile."""
        self.wait(max(0.0, seconds))


def module(clock):
    """A fresh `time` module: CPython's functions where MicroPython has the same, its own ticks and sleeps."""
    m = types.ModuleType("time")
    for name in dir(host_time):
        if not name.startswith("_"):
            setattr(m, name, getattr(host_time, name))
    m.ticks_us = lambda: clock.us() & (TICKS_PERIOD - 1)
    m.ticks_ms = lambda: (clock.us() // 1000) & (TICKS_PERIOD - 1)
    m.ticks_cpu = m.ticks_us
    m.ticks_diff, m.ticks_add = ticks_diff, ticks_add
    m.sleep = clock.sleep
    m.sleep_ms = lambda ms: clock.sleep(ms / 1000)
    m.sleep_us = lambda us: clock.sleep(us / 1e6)
    return m
