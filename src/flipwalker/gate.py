"""The gate every request passes before its route, the same on `flipwalker serve` and the firmware.

Host and Origin allow-lists (403: DNS rebinding and cross-site pages), the token check in constant time
(401) with a lockout after repeated wrong tokens (429), the media type a command must come as (415), and
which connection to drop when a new one finds every place taken (`victim`: so a stranger's idle or
panel-fetching connections can never keep the e-stop out).
The limits and names are the protocol's (protocol.TOKEN_HEADER, WRONG_TOKENS, LOCKOUT_S, JSON_TYPE...);
this module applies them. MicroPython-safe, like protocol.py: no typing, dataclasses, enum or numpy.
"""

from flipwalker import protocol
from flipwalker.protocol import shown


def presented_token(header, query):
    """The token a request presents: the TOKEN_HEADER's "Bearer <token>", else the TOKEN_QUERY value, else None.

    `header` and `query` are those values as the request has them (None when absent)."""
    if header and header.startswith("Bearer "):
        return header[len("Bearer "):]
    return query


def needs_token(path):
    """Whether a request for `path` must present the token: /api/* and /stream (the panel and /docs need none)."""
    return path.startswith("/api/") or path == "/stream"


def token_refused(given):
    """The 401 text for a request that presented `given` (None: no token) instead of the right one."""
    how = "send '%s: Bearer <token>' or ?%s=<token>" % (protocol.TOKEN_HEADER, protocol.TOKEN_QUERY)
    return ("token required: " if given is None else "wrong token: ") + how


def same(given, expected):
    """Whether string `given` equals `expected`, in time that depends on len(expected) only, not on where
    (or whether) they differ. Lengths differing is folded into the result, not returned early."""
    try:
        a, b = given.encode(), expected.encode()
    except (UnicodeError, AttributeError):
        return False
    diff = len(a) ^ len(b)
    n = len(a)
    for i in range(len(b)):
        diff |= (a[i] if i < n else 0) ^ b[i]
    return diff == 0


def content_type_refused(value):
    """The 415 text for a command body sent as media type `value` (a Content-Type header, or None), or
    None when it is JSON. A form or text/plain body is what a cross-site page can send without asking."""
    media = (value or "").split(";")
    if media[0].strip().lower() == protocol.JSON_TYPE:
        for param in media[1:]:
            if param.strip().lower().replace(" ", "") not in ("charset=utf-8", ""):
                break
        else:
            return None
    return "send the command as Content-Type: %s (UTF-8), got %s" % (protocol.JSON_TYPE, shown(value))


def _host_name(netloc):
    """The lower-case host name of 'name[:port]' or '[v6]:port'."""
    netloc = netloc.strip().lower()
    if netloc.startswith("["):
        return netloc[:netloc.find("]") + 1]
    return netloc.split(":")[0]


def _ip_literal(name):
    if name.startswith("[") and name.endswith("]"):
        return len(name) > 2 and all(c in "0123456789abcdef:." for c in name[1:-1])
    parts = name.split(".")
    return len(parts) == 4 and all(p.isdigit() and len(p) <= 3 and int(p) <= 255 for p in parts)


def host_allowed(netloc, names=()):
    """Whether a Host header (or an Origin's host) may be served: loopback names, any IP address literal
    (DNS rebinding needs a name that resolves to us), and the configured `names` (lower case)."""
    name = _host_name(netloc)
    return name == "localhost" or _ip_literal(name) or name in names


ANSWERING, SILENT, RECEIVING = 0, 1, 2  # a connection's stage, in the order they are dropped (gate.victim)


def victim(seats, newcomer, limit, per_address, share=None):
    """The connection to drop so that `newcomer` (already one of `seats`) may be served; None when there is
    room, or when the only ones that could go are `fresh` (opened so lately that what they sent may not have
    been read yet: the next newcomer looks again); `newcomer` itself when every other connection presented
    the token (then it is refused).

    A seat has `address`, `trusted` (it presented the right token: never dropped for a newcomer), `stage`
    (ANSWERING a request; SILENT: nothing received since it opened or since its last answer; RECEIVING a
    request), `active` (when it last received or sent), and `dropped` once dropped. The least recently
    active one goes (esp_http_server's LRU purge), first of those being answered (a stranger's panel file:
    it can fetch it again), then of the silent ones (one just opened may be an e-stop still on its way),
    then of those whose request is arriving, from the
    newcomer's own address once that address holds more than `per_address` untrusted connections, else from
    anyone's once all untrusted ones are more than `share` (default: half of `limit`) or all are more than
    `limit`. A newcomer is always served at once, so an e-stop sent over a fresh connection is read before
    `limit` newer connections (or `per_address` from its address) could push it out; and a stranger who
    floods from one address takes at most `per_address` places from the others."""
    live = [s for s in seats if not s.dropped]
    strangers = [s for s in live if not s.trusted]
    same = [s for s in strangers if s.address == newcomer.address]
    if len(same) > per_address:
        pool = same
    elif len(live) > limit or len(strangers) > (limit // 2 if share is None else share):
        pool = strangers
    else:
        return None
    best, waiting = None, False
    for seat in pool:
        if seat is newcomer:
            continue
        if seat.fresh:
            waiting = True
        elif best is None or (seat.stage, seat.active) < (best.stage, best.active):
            best = seat
    return best if best is not None or waiting else newcomer


class Gate:
    """The checks every request passes before its route, the same on both servers: Host and Origin
    (403), then, for /api/* and /stream, the token (401) with a lockout after repeated wrong ones (429).

    `names`: host names to serve besides loopback and IP literals. `limit` wrong tokens from one address
    within `window_s` lock it out for `lockout_s`, right token or not; `limit_all` from all addresses
    together (many addresses, each under `limit`) lock out every address that has not presented the right
    token within `window_s`: the guessing stops, the operator's e-stop does not. At most `clients`
    addresses are remembered, of each kind."""

    def __init__(self, token, names=(), limit=protocol.WRONG_TOKENS, window_s=protocol.WRONG_TOKEN_WINDOW_S,
                 lockout_s=protocol.LOCKOUT_S, clients=64, limit_all=protocol.WRONG_TOKENS_ALL):
        if not isinstance(token, str) or not token:
            raise ValueError("a non-empty token is required")
        self.token = token
        self.names = tuple(n.lower() for n in names)
        self.limit, self.window_s, self.lockout_s, self.clients = limit, window_s, lockout_s, clients
        self.limit_all = limit_all
        self._wrong = {}  # address -> [first wrong token time, count, locked until]
        self._all = [0.0, 0, 0.0]  # the same, for all addresses together
        self._known = {}  # address -> when it last presented the right token

    def refused(self, path, host, origin, header, query, client, now):
        """None if the request may go on; else (HTTP status, error text). `header`/`query` are the
        Authorization header and the ?token= value; `client` the peer address; `now` seconds."""
        if host is not None and not host_allowed(host, self.names):
            return 403, ("host %s is not served here (DNS rebinding?): use an IP address, localhost, or a "
                         "name given to the server" % shown(host))
        if origin is not None and not self._same_origin(origin, host):
            return 403, "origin %s may not use this API: open the panel from this server" % shown(origin)
        if not needs_token(path):
            return None
        entry = self._wrong.get(client)
        if entry and now < entry[2]:
            return 429, "too many wrong tokens from %s: try again in %d s" % (client, int(entry[2] - now) + 1)
        seen = self._known.get(client)
        if now < self._all[2] and (seen is None or now - seen > self.window_s):
            return 429, ("too many wrong tokens from many addresses: try again in %d s (addresses that "
                         "presented the right token lately are let in)" % (int(self._all[2] - now) + 1))
        given = presented_token(header, query)
        if given is not None and same(given, self.token):
            _remember(self._known, client, now, self.clients)
            return None
        if given is not None:
            self._count(client, now)
        return 401, token_refused(given)

    def admits(self, header, query):
        """Whether the token a request presents (`header`, `query` as for `refused`) is the right one. No
        count, no lockout: for telling the operator's connections from a stranger's, not for letting in."""
        given = presented_token(header, query)
        return given is not None and same(given, self.token)

    def _same_origin(self, origin, host):
        for scheme in ("http://", "https://"):
            if origin.lower().startswith(scheme):
                netloc = origin[len(scheme):]
                return (host is not None and netloc.lower() == host.strip().lower()) or \
                    _host_name(netloc) in self.names
        return False  # "null" (a sandboxed frame, a file:// page) or junk

    def _count(self, client, now):
        entry = self._wrong.get(client)
        if entry is None:
            if len(self._wrong) >= self.clients:  # forget the longest-known address
                self._wrong.pop(_oldest(self._wrong, lambda e: e[0]))
            entry = self._wrong[client] = [now, 0, 0.0]
        for counted, limit in ((entry, self.limit), (self._all, self.limit_all)):
            if now - counted[0] > self.window_s:  # a window past its end starts again
                counted[0], counted[1] = now, 0
            counted[1] += 1
            if counted[1] >= limit:
                counted[0], counted[1], counted[2] = now, 0, now + self.lockout_s


def _oldest(table, when):
    """The key of `table` whose value is the oldest by `when(value)`."""
    oldest = None
    for key in table:
        if oldest is None or when(table[key]) < when(table[oldest]):
            oldest = key
    return oldest


def _remember(table, key, now, most):
    """table[key] = now, forgetting the oldest entry where `most` are kept already."""
    if key not in table and len(table) >= most:
        table.pop(_oldest(table, lambda t: t))
    table[key] = now
