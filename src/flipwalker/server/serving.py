"""uvicorn as `flipwalker serve` and the tests run it: a read timeout on every request and a connection cap
that a stranger cannot use to keep the e-stop out.

uvicorn waits for the rest of a request as long as the client likes (its keep-alive timer starts only after
a first response), so a client that sends half a request holds its connection for ever, and a few thousand
of them hold the server. `GuardedH11Protocol` gives each request READ_TIMEOUT_S from its first byte (or from
the connection, or from the previous response) to arrive whole, else answers 408 and closes; and refuses a
connection beyond `max_connections` with a 503 only when every other one presented the token. Else
a new connection is always served, and the least recently active connection without the token is dropped
to make room (gate.victim: from the newcomer's own address once it holds PER_ADDRESS of them, from anyone's
once they are more than half the places): so idle
sockets and `GET /panel.js` loops, which need no token, can fill the server but never keep a new e-stop
out. A connection is known to hold the token from the first bytes of its request, peeked from the socket
as it is accepted (a burst of accepts cannot push out an e-stop that is already in the kernel's buffer)
and read again as they arrive. A response that is streaming (the camera, the events) is never cut by the
timeout: it covers what the client sends, not what it receives.
"""

import socket
from urllib.parse import parse_qs, urlsplit

import uvicorn
from uvicorn.protocols.http.h11_impl import H11Protocol

from flipwalker import gate, protocol

MAX_CONNECTIONS = 64  # a panel holds three or four (events, camera, a command or two)
PER_ADDRESS = 8  # connections without the token one address may hold before its own oldest go (the panel
# fetches its three files without it; everything else it opens carries the token)
HEAD_BYTES = 8192  # how much of a request is looked at for its token (h11's limit for the head is 16 KiB)


def _close_with(transport, code, reason, text):
    body = ('{"error": "%s"}' % text).encode()
    transport.write(b"HTTP/1.1 %d %s\r\ncontent-type: application/json\r\nconnection: close\r\n"
                    b"content-length: %d\r\n\r\n%s" % (code, reason, len(body), body))
    transport.close()


def head_token(head):
    """The token the head of an HTTP request (bytes, maybe cut short) presents: its Authorization header's
    "Bearer <token>", else the request target's ?token=, else None. Only whole lines are read."""
    lines = head.split(b"\r\n")[:-1]  # the last piece may be a line still arriving
    if not lines:
        return None
    header = None
    for line in lines[1:]:
        if not line:
            break
        name, _, value = line.partition(b":")
        if name.strip().lower() == protocol.TOKEN_HEADER.lower().encode():
            header = value.strip().decode("latin-1")
    parts = lines[0].split(b" ")
    query = parse_qs(urlsplit(parts[1].decode("latin-1")).query).get(protocol.TOKEN_QUERY) if len(parts) == 3 else None
    return gate.presented_token(header, query[0] if query else None)


def _peek(transport):
    """What the client has sent so far without taking it from the socket (b"" if nothing, or no socket)."""
    wrapped = transport.get_extra_info("socket")
    if wrapped is None:
        return b""
    sock = socket.socket(fileno=wrapped.fileno())
    try:
        return sock.recv(HEAD_BYTES, socket.MSG_PEEK | getattr(socket, "MSG_DONTWAIT", 0))
    except OSError:  # nothing yet (BlockingIOError), or gone
        return b""
    finally:
        sock.detach()  # the fd stays the transport's


class GuardedH11Protocol(H11Protocol):
    """uvicorn's H11Protocol under the limits its subclass from guarded_protocol sets: the read deadline, the
    connection cap (gate.victim picks whom to drop), and trust for connections that present the token."""

    read_timeout_s, max_connections, per_address = protocol.READ_TIMEOUT_S, MAX_CONNECTIONS, PER_ADDRESS
    token_ok = None  # a staticmethod of a presented token: True for the right one (None: nobody is trusted)

    def connection_made(self, transport):
        super().connection_made(transport)
        self._read_timer = None
        self.address = self.client[0] if self.client else None
        self.active = self.loop.time()
        self.trusted, self._head = False, b""
        peeked = _peek(transport)
        self._spoke = bool(peeked)
        self._look(peeked)
        chosen = gate.victim(self.connections, self, self.max_connections, self.per_address)
        if chosen is self:
            _close_with(transport, 503, b"Service Unavailable", "too many connections (at most %d, all "
                        "with the token): try again later" % self.max_connections)
            return
        if chosen is not None:
            chosen.drop()
        self._arm()

    fresh = False  # what a new connection sent is peeked at once, so none needs to wait to be judged

    @property
    def dropped(self):
        return self.transport.is_closing()

    @property
    def busy(self):
        return self.cycle is not None and not self.cycle.response_complete

    @property
    def stage(self):
        return gate.ANSWERING if self.busy else gate.RECEIVING if self._spoke else gate.SILENT

    def drop(self):
        """Make room for a newer connection: an idle one is told why, a busy one is cut."""
        if self.busy:
            self.transport.close()
        else:
            _close_with(self.transport, 503, b"Service Unavailable",
                        "connection dropped to make room for a newer one (at most %d)" % self.max_connections)

    def _look(self, head):
        """Mark the connection trusted once the head of its first request presents the right token."""
        if not self.trusted and self.token_ok is not None:
            given = head_token(head[:HEAD_BYTES])
            self.trusted = given is not None and self.token_ok(given)

    def data_received(self, data):
        self.active, self._spoke = self.loop.time(), True
        if not self.trusted and len(self._head) < HEAD_BYTES:
            self._head += data
            self._look(self._head)
        super().data_received(data)

    def _arm(self):
        if self._read_timer is not None:
            self._read_timer.cancel()
        self._read_timer = self.loop.call_later(self.read_timeout_s, self._read_timeout)

    def on_response_complete(self):
        self.active, self._spoke = self.loop.time(), False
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
                        "the request did not arrive whole within %g s" % self.read_timeout_s)


def guarded_protocol(read_timeout_s=protocol.READ_TIMEOUT_S, max_connections=MAX_CONNECTIONS,
                     token_ok=None, per_address=PER_ADDRESS):
    """A GuardedH11Protocol class with these limits (a class per set, so tests can use short ones). token_ok: a
    function of a presented token, True when it is the right one (None: no connection is trusted)."""
    return type("GuardedH11Protocol", (GuardedH11Protocol,), {
        "read_timeout_s": read_timeout_s, "max_connections": max_connections, "per_address": per_address,
        "token_ok": None if token_ok is None else staticmethod(token_ok)})


def config(app, read_timeout_s=protocol.READ_TIMEOUT_S, max_connections=MAX_CONNECTIONS, per_address=PER_ADDRESS,
           **options):
    """uvicorn.Config for `app` with the guarded protocol (h11, so the limits apply whatever is installed);
    the connections that present `app.state.token_ok`'s token are never dropped for a newer one."""
    options.setdefault("log_level", "warning")
    token_ok = getattr(getattr(app, "state", None), "token_ok", None)
    return uvicorn.Config(app, http=guarded_protocol(read_timeout_s, max_connections, token_ok, per_address),
                          **options)
