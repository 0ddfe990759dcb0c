"""`serve --robots N`: one app per robot (app.create_app over its own backend), each under its own prefix.

/r1/..., /r2/... are robot 1's, robot 2's: the same API and panel (whose paths are relative, so the panel
at /r2/ talks to /r2/api/...); a bare path is robot 1's, so a one-robot client works unchanged. The apps
share one gate.Gate: every request is checked once, by the app that answers it, and wrong tokens count
across robots. The dispatcher starts and closes every backend itself (a mounted app's lifespan never runs).
"""

import re
from types import SimpleNamespace

from flipwalker.gate import Gate
from flipwalker.server.app import create_app

PREFIX = re.compile(r"/(r[1-9])(/.*)?", re.S)  # fullmatch: "$" would also match before a final newline


def robot_name(index):
    """The prefix of robot `index` (0-based) without slashes: "r1", "r2", ... (sim.physics.prefix)."""
    return "r%d" % (index + 1)


class Closing:
    """Every app's `state.closing` event behind one: set() ends the streams of all of them."""

    def __init__(self, events):
        self.events = events

    def set(self):
        for event in self.events:
            event.set()

    def is_set(self):
        return all(event.is_set() for event in self.events)


class Robots:
    """ASGI app: a request under /rN/ goes to robot N's app with the prefix taken off; /rN to /rN/."""

    def __init__(self, backends, token, names=()):
        gate = Gate(token, names)
        robots = [robot_name(i) for i in range(len(backends))]
        self.backends = backends
        self.apps = {name: create_app(b, token, names, gate, robots=(robots, name)) for name, b in zip(robots, backends)}
        self.first = self.apps[robots[0]]
        self.state = SimpleNamespace(closing=Closing([a.state.closing for a in self.apps.values()]),
                                     token_ok=self.first.state.token_ok)

    async def __call__(self, scope, receive, send):
        if scope["type"] == "lifespan":
            return await self._lifespan(receive, send)
        match = PREFIX.fullmatch(scope.get("path", ""))
        if match is None or match.group(1) not in self.apps:
            return await self.first(scope, receive, send)
        if match.group(2) is None:
            query = scope.get("query_string", b"").decode("latin-1")
            location = scope["path"] + "/" + ("?" + query if query else "")
            await send({"type": "http.response.start", "status": 308,
                        "headers": [(b"location", location.encode("latin-1")), (b"content-length", b"0")]})
            return await send({"type": "http.response.body", "body": b""})
        rest, prefix, raw = match.group(2), ("/" + match.group(1)).encode(), scope.get("raw_path")
        # the raw path as it came (percent-encoded ASCII), the prefix off; the decoded one may hold any character
        child = dict(scope, path=rest, raw_path=raw[len(prefix):] if raw and raw.startswith(prefix)
                     else rest.encode("utf-8"))
        return await self.apps[match.group(1)](child, receive, send)

    async def _lifespan(self, receive, send):
        while True:
            message = await receive()
            if message["type"] == "lifespan.startup":
                try:
                    for backend in self.backends:
                        await backend.start()
                except Exception as error:
                    return await send({"type": "lifespan.startup.failed", "message": str(error)})
                await send({"type": "lifespan.startup.complete"})
            elif message["type"] == "lifespan.shutdown":
                for backend in self.backends:
                    await backend.close()
                return await send({"type": "lifespan.shutdown.complete"})
