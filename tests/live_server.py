"""A real uvicorn server in a thread (server and firmware tests), and polling for a final outcome."""

import threading
import time

from flipwalker import protocol
from polling import wait_for


TOKEN = "test-token"
AUTH = {"Authorization": "Bearer " + TOKEN}


class LiveServer:
    """uvicorn serving `app` from a thread on 127.0.0.1:<free port>."""

    def __init__(self, app):
        import uvicorn

        from flipwalker.server.app import listening_socket

        self.app = app
        self.sock = listening_socket("127.0.0.1", 0)
        self.url = "http://127.0.0.1:%d" % self.sock.getsockname()[1]
        self.server = uvicorn.Server(uvicorn.Config(app, log_level="warning", timeout_graceful_shutdown=1))
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True)

    def __enter__(self):
        self.thread.start()
        deadline = time.monotonic() + 20
        while not self.server.started:
            assert time.monotonic() < deadline, "uvicorn did not start"
            time.sleep(0.02)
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
