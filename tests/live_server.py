"""A real uvicorn server in a thread (server and firmware tests), and polling for a final outcome."""

import threading
import time

from flipwalker import protocol
from polling import wait_for


TOKEN = "test-token"
AUTH = {"Authorization": "Bearer " + TOKEN}


class LiveServer:
    """uvicorn serving `app` from a thread on 127.0.0.1:<free port>."""

    def __init__(self, app, **limits):
        """limits: serving.config's read_timeout_s and max_connections (else the served defaults)."""
        import uvicorn

        from flipwalker.server import serving
        from flipwalker.server.app import listening_socket

        self.app = app
        self.sock = listening_socket("127.0.0.1", 0)
        self.url = "http://127.0.0.1:%d" % self.sock.getsockname()[1]
        self.server = uvicorn.Server(serving.config(app, timeout_graceful_shutdown=1, **limits))
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True)

    def __enter__(self):
        self.thread.start()
        assert wait_for(lambda: self.server.started, 20, 0.02), "uvicorn did not start"
        return self

    def __exit__(self, *exc):
        self.app.state.closing.set()
        self.server.should_exit = True
        self.thread.join(timeout=10)


def final_record(client, command_id, timeout):
    """The command's record once final, or fail after `timeout` s with its last record."""
    last = {}

    def final():
        last.update(client.get("/api/command/%d" % command_id).json())
        return last if last.get("status") in protocol.FINAL else None

    assert wait_for(final, timeout, 0.1), "command #%d not final after %s s: %s" % (command_id, timeout, last)
    return last


class Driver:
    """A client that behaves as the panel does: its first motion (or `clear`) takes the lease, every command
    it sends carries it, and while it holds one a thread sends a keepalive every `period` s (the panel's
    rate), so its motions run as long as they last. Everything else goes to the httpx client underneath."""

    def __init__(self, http, period=0.2):
        self.http, self.period = http, period
        self.lease = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)
        self._thread.start()

    def __getattr__(self, name):
        return getattr(self.http, name)

    def command(self, body):
        """POST /api/command with `body` (a dict) under this client's lease; the response."""
        if self.lease is not None and isinstance(body, dict) and "lease" not in body:
            body = {**body, "lease": self.lease}
        response = self.http.post("/api/command", json=body)
        answer = response.json() if response.headers.get("content-type", "").startswith("application/json") else {}
        if "lease" in answer:
            self.lease = answer["lease"]
        elif response.status_code == 409 and "has ended" in (answer.get("reason") or ""):
            self.lease = None
        return response

    def _beat(self):
        while not self._stop.wait(self.period):
            lease = self.lease
            if lease is not None:
                try:
                    self.http.post("/api/command", json={"cmd": "keepalive", "lease": lease})
                except Exception:  # the server is going away: nothing to keep alive
                    pass

    def close(self):
        """Stop the keepalives and release the lease (a client that says goodbye)."""
        self._stop.set()
        self._thread.join(timeout=5)
        if self.lease is not None:
            self.http.post("/api/command", json={"cmd": "release", "lease": self.lease})
            self.lease = None


def killable(url, body, token=TOKEN):
    """(process, its answer) of tests/killable_client.py sending `body` and then keepalives until killed."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parent / "killable_client.py"
    process = subprocess.Popen([sys.executable, str(script), url, token, json.dumps(body)],
                               stdout=subprocess.PIPE, text=True)
    return process, json.loads(process.stdout.readline())


def kill(process):
    """SIGKILL `process` (no goodbye) and return the monotonic time it was killed at."""
    process.kill()
    killed = time.monotonic()
    process.wait(timeout=5)
    return killed
