"""`flipwalker serve` as a user meets it: help, one-line errors with exit code 2, a printed token and URL."""

import os
import signal
import socket
import subprocess
import sys

import httpx
import pytest

ENV = {**os.environ, "PYTHONUNBUFFERED": "1"}


def serve(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "flipwalker", "serve", *args], capture_output=True,
                          text=True, timeout=timeout, env=ENV)


def test_help_names_every_option():
    out = serve("--help")
    assert out.returncode == 0
    for option in ("--host", "--port", "--token", "--speed", "--terrain", "--model", "--robot"):
        assert option in out.stdout


@pytest.mark.parametrize("args,words", [
    (["--model", "XL"], "--model must be S or L"),
    (["--speed", "0"], "speed must be in"),
    (["--robot", "robot.local"], "--robot must be an http"),
])
def test_bad_options_are_one_line_errors(args, words):
    out = serve(*args)
    assert out.returncode == 2
    assert words in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_busy_port_is_a_one_line_error():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        out = serve("--port", str(busy.getsockname()[1]), "--robot", "http://127.0.0.1:9")
    assert out.returncode == 2 and "cannot listen" in out.stderr and "Traceback" not in out.stderr


def test_serve_prints_a_token_and_the_panel_url():
    process = subprocess.Popen([sys.executable, "-m", "flipwalker", "serve", "--port", "0", "--robot",
                                "http://127.0.0.1:9"], stdout=subprocess.PIPE, text=True, env=ENV)
    try:
        line = process.stdout.readline()
        assert "http://127.0.0.1:" in line and "#token=" in line
        url, token = line.split()[-1].split("#token=")
        assert len(token) >= 16
        assert httpx.get(url + "api/status", timeout=5).status_code == 401
        assert httpx.get(url, timeout=5).status_code == 200
    finally:
        process.terminate()
        process.wait(timeout=10)


def test_ctrl_c_ends_the_open_streams_and_exits_cleanly():
    process = subprocess.Popen([sys.executable, "-m", "flipwalker", "serve", "--port", "0"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=ENV)
    try:
        url, token = process.stdout.readline().split()[-1].split("#token=")
        with httpx.stream("GET", url + "stream", params={"token": token}, timeout=20) as camera, \
                httpx.stream("GET", url + "api/events", params={"token": token}, timeout=20) as events:
            assert next(camera.iter_bytes()).startswith(b"--frame")
            assert next(events.iter_lines()).startswith("retry")
            process.send_signal(signal.SIGINT)
            assert process.wait(timeout=10) in (0, 130)  # 130: the shell's code for an exit on SIGINT
    finally:
        process.kill()
    assert "Traceback" not in process.stderr.read()


def test_launch_reports_why_serve_did_not_start():
    from flipwalker.server import launch

    with pytest.raises(launch.LaunchError, match="model"):
        launch.serve("--model", "Q")
