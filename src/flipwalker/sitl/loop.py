"""The firmware's asyncio event loop on the board's clock: loop.time() is the twin's time, and whenever
the loop would sleep, the twin moves on instead (sitl.clock.BoardClock.wait).

Lockstep holds the twin still while a TCP exchange is open on the loop (a connected socket registered
with its selector: a request being sent, read or answered), so a client in the same loop, the walker,
has each request answered at the instant it sent it, however the host schedules the two ends: a lockstep
run is a function of its seed and its commands. An exchange that stays open (an /api/events stream) lets
the twin move again after HOLD_S of wall time. The selector also ends the loop when the board halts.
"""

import asyncio
import selectors
import socket
import time

from flipwalker.sitl.board import Halt

HOLD_S = 2.0  # lockstep: wall seconds one open exchange may hold the twin still
POLL_S = 0.05  # wall seconds per wait for an open exchange's bytes


def is_exchange(fd):
    """Whether `fd` is a connected TCP socket: neither a listener nor the loop's own socket pair."""
    try:
        sock = socket.socket(fileno=fd)
    except OSError:
        return False
    try:
        return (sock.family in (socket.AF_INET, socket.AF_INET6) and sock.type == socket.SOCK_STREAM
                and not sock.getsockopt(socket.SOL_SOCKET, socket.SO_ACCEPTCONN))
    except OSError:
        return False
    finally:
        sock.detach()  # the fd stays the loop's


class BoardSelector(selectors.DefaultSelector):
    def __init__(self, clock, board):
        super().__init__()
        self.clock, self.board = clock, board
        self.exchanges = set()
        self._held = None  # wall time an exchange began to hold the twin

    def register(self, fileobj, events, data=None):
        key = super().register(fileobj, events, data)
        if is_exchange(key.fd):
            self.exchanges.add(key.fd)
        return key

    def unregister(self, fileobj):
        key = super().unregister(fileobj)
        self.exchanges.discard(key.fd)
        return key

    def select(self, timeout=None):
        self.board.check()
        events = super().select(0)
        if events or timeout == 0:
            return events
        if self.clock.lockstep and self.exchanges and self.board.on:
            wall = time.perf_counter()
            self._held = self._held or wall
            if wall - self._held < HOLD_S:
                return super().select(POLL_S)
        self._held = None
        return self.clock.wait(timeout, super().select)


class BoardLoop(asyncio.SelectorEventLoop):
    def __init__(self, clock, board):
        super().__init__(BoardSelector(clock, board))
        self.clock = clock

    def time(self):
        return self.clock.now()

    def call_exception_handler(self, context):
        """A task the board's halt ended is no error of the firmware's: nothing outlives a reset."""
        if not isinstance(context.get("exception"), Halt):
            super().call_exception_handler(context)


class BoardPolicy(asyncio.DefaultEventLoopPolicy):
    """asyncio.run in the firmware's main.run makes a BoardLoop; the first one also starts `ground`
    (coroutine functions: the walker) as tasks beside the firmware's own, each one after a reset
    `after_reset`."""

    def __init__(self, clock, board, ground=(), after_reset=()):
        super().__init__()
        self.clock, self.board, self.ground, self.after_reset = clock, board, list(ground), list(after_reset)
        self.tasks = []

    def new_event_loop(self):
        loop = BoardLoop(self.clock, self.board)
        ground, self.ground = self.ground, self.after_reset
        for coroutine in ground:
            loop.call_soon(lambda c=coroutine: self.tasks.append(loop.create_task(c())))
        return loop
