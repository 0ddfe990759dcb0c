"""uvicorn as `flipwalker serve` and the tests run it: a read timeout on every request and a connection cap.

uvicorn waits for the rest of a request as long as the client likes (its keep-alive timer starts only after
a first response), so a client that sends half a request holds its connection for ever, and a few thousand
of them hold the server. `GuardedH11Protocol` gives each request READ_TIMEOUT_S from its first byte (or from
the connection, or from the previous response) to arrive whole, else answers 408 and closes; and refuses a
connection beyond `max_connections` at once with a 503. A response that is streaming (the camera, the
events) is never cut: the timeout covers what the client sends, not what it receives.
"""

import uvicorn
from uvicorn.protocols.http.h11_impl import H11Protocol

from flipwalker import protocol

MAX_CONNECTIONS = 64  # a panel holds three or four (events, camera, a command or two)


def _close_with(transport, code, reason, text):
    body = ('{"error": "%s"}' % text).encode()
    transport.write(b"HTTP/1.1 %d %s\r\ncontent-type: application/json\r\nconnection: close\r\n"
                    b"content-length: %d\r\n\r\n%s" % (code, reason, len(body), body))
    transport.close()


def guarded_protocol(read_timeout_s=protocol.READ_TIMEOUT_S, max_connections=MAX_CONNECTIONS):
    """An H11Protocol class with these limits (a class per pair, so tests can use short ones)."""

    class GuardedH11Protocol(H11Protocol):
        def connection_made(self, transport):
            super().connection_made(transport)
            self._read_timer = None
            if len(self.connections) > max_connections:
                _close_with(transport, 503, b"Service Unavailable",
                            "too many connections (at most %d): try again later" % max_connections)
                return
            self._arm()

        def _arm(self):
            if self._read_timer is not None:
                self._read_timer.cancel()
            self._read_timer = self.loop.call_later(read_timeout_s, self._read_timeout)

        def on_response_complete(self):
            super().on_response_complete()
            if not self.transport.is_closing():
                self._arm()  # the next request on this connection gets its own time

        def connection_lost(self, exc):
            if getattr(self, "_read_timer", None) is not None:
                self._read_timer.cancel()
            super().connection_lost(exc)

        def _read_timeout(self):
            self._read_timer = None
            cycle = self.cycle
            waiting = cycle is None or cycle.response_complete or (cycle.more_body and not cycle.response_started)
            if waiting and not self.transport.is_closing():  # else the request is in: its response may stream
                _close_with(self.transport, 408, b"Request Timeout",
                            "the request did not arrive whole within %g s" % read_timeout_s)

    return GuardedH11Protocol


def config(app, read_timeout_s=protocol.READ_TIMEOUT_S, max_connections=MAX_CONNECTIONS, **options):
    """uvicorn.Config for `app` with the guarded protocol (h11, so the limits apply whatever is installed)."""
    options.setdefault("log_level", "warning")
    return uvicorn.Config(app, http=guarded_protocol(read_timeout_s, max_connections), **options)
