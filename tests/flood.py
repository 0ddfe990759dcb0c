"""The stranger's flood (tests/flood_client.py in its own process, so it competes with the server as a real
one would) and an e-stop sent over a new connection while it runs: for both bodies' servers."""

import contextlib
import json
import socket
import subprocess
import sys
import time
from pathlib import Path

TRIES = 20  # e-stops per flood
WITHIN_S = 1.0  # each must be answered and latched within this


@contextlib.contextmanager
def flood(port, idle, pipelined, seconds=60):
    """`idle` + `pipelined` connections without the token to 127.0.0.1:`port` while the block runs;
    yields the process (its "opened N" line is read at the end into `.opened`). The block starts 0.5 s after
    every connection was opened once: the first storm of simultaneous connects overflows the kernel's accept
    queue (microdot's backlog is 100), and a dropped SYN is retried only after 1 s, before any server code
    could help; what is measured is the flood that follows."""
    script = Path(__file__).resolve().parent / "flood_client.py"
    process = subprocess.Popen([sys.executable, str(script), str(port), str(idle), str(pipelined), str(seconds)],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().strip() == "ready", "the flood did not start"
        time.sleep(0.5)
        yield process
        out, _ = process.communicate("", timeout=10)
        process.opened = int(out.split()[-1])
    finally:
        process.kill()
        process.wait(10)


def estop(port, token, timeout=WITHIN_S):
    """POST {"cmd": "estop"} with the token over a new connection to 127.0.0.1:`port`: (status code or None
    when no answer came within `timeout` s, seconds from connect to the whole answer)."""
    code, seconds, _ = command(port, token, {"cmd": "estop"}, timeout)
    return code, seconds


def command(port, token, obj, timeout=WITHIN_S):
    """POST the command `obj` with the token over a new connection: (status code or None, seconds, the
    answer's JSON body or None)."""
    body = json.dumps(obj).encode()
    request = (b"POST /api/command HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer %s\r\nContent-Type: "
               b"application/json\r\nContent-Length: %d\r\nConnection: close\r\n\r\n%s" % (token.encode(), len(body), body))
    started = time.monotonic()
    answer = b""
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=timeout) as sock:
            sock.sendall(request)
            while time.monotonic() - started < timeout:
                sock.settimeout(max(0.001, timeout - (time.monotonic() - started)))
                chunk = sock.recv(4096)
                if not chunk:
                    break
                answer += chunk
    except OSError:  # refused, reset, or no answer in time: no status
        pass
    elapsed = time.monotonic() - started
    head, _, rest = answer.partition(b"\r\n\r\n")
    try:
        code = int(head.split(b" ", 2)[1])
    except (IndexError, ValueError):
        return None, elapsed, None
    try:
        return code, elapsed, json.loads(rest)
    except ValueError:
        return code, elapsed, None
