"""README's commands: `scripts/run.py` hands its arguments to `flipwalker serve` (scripts/bootstrap.run), and a
SIGTERM to it stops the server it started instead of leaving it on its port."""

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import httpx

from polling import wait_for

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
# what scripts/run.py does once .venv is set up (its `ensure` would install the [sim,server] extras)
RUN = ("import sys; sys.path.insert(0, %r); from bootstrap import run; "
       "sys.exit(run(sys.executable, ['-m', 'flipwalker', 'serve', *sys.argv[1:]]))" % str(SCRIPTS))


def listening(port):
    with socket.socket() as probe:
        probe.settimeout(0.5)
        return probe.connect_ex(("127.0.0.1", port)) == 0


def answers(url):
    try:
        return httpx.get(url, timeout=1).status_code == 200
    except httpx.TransportError:
        return False


def test_sigterm_to_the_run_script_stops_the_server_it_started():
    script = subprocess.Popen([sys.executable, "-c", RUN, "--port", "0", "--robot", "http://127.0.0.1:9"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        line = script.stdout.readline()
        url = line.split()[-1].split("#")[0]
        port = int(url.rstrip("/").rsplit(":", 1)[1])
        assert wait_for(lambda: answers(url), 10)  # uvicorn is serving (its signal handlers are in place)
        script.send_signal(signal.SIGTERM)
        code = script.wait(timeout=15)
        assert wait_for(lambda: not listening(port), 5), "the server still listens on %d" % port
        assert code in (0, 143)  # the server shut down (uvicorn re-raises the SIGTERM: 128 + 15), passed back
    finally:
        script.kill()
    assert "Traceback" not in script.stderr.read()
