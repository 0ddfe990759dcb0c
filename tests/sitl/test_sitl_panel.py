"""The panel the firmware itself serves under `flipwalker sitl` (its microdot server on a real port, the
twin in real time), in Debian chromium: a user logs in with the bundle's token, flips the robot forward a
cycle and latches the e-stop, and the firmware's own status says it happened."""

import os
import re
import subprocess
import sys
import tempfile
import time

import httpx
import pytest

from flipwalker.design.params import MODEL_L
from needs import unavailable
from panel.panel_kit import ARGS, CHROMIUM
from polling import wait_for

PROXY_TOKEN = "laptop-token-7"  # serve --robot's own token, beside the bundle's
STARTED = re.compile(r"(http://127\.0\.0\.1:\d+/)\s+token (\S+)")


def _started(log, process, seconds=60):
    """(URL, token) once `flipwalker sitl` says where its firmware serves; fails if it exits first."""
    def said():  # its line, or True once it has exited without one
        log.seek(0)
        return STARTED.search(log.read()) or process.poll() is not None

    found = wait_for(said, seconds, 0.2)
    if isinstance(found, re.Match):
        return found.group(1), found.group(2)
    log.seek(0)
    pytest.fail("flipwalker sitl did not start: " + log.read()[-2000:])


@pytest.fixture(scope="module")
def board():
    """(panel URL, token, authorised client) of `flipwalker sitl --model L` as a user starts it."""
    log = tempfile.TemporaryFile("w+")  # the process's stderr: a pipe nobody reads could stall it
    process = subprocess.Popen([sys.executable, "-m", "flipwalker", "sitl", "--model", "L", "--quiet"],
                               stdout=subprocess.DEVNULL, stderr=log, text=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1", "COLUMNS": "200"})
    try:
        url, token = _started(log, process)
        with httpx.Client(base_url=url, headers={"Authorization": "Bearer " + token}, timeout=10) as client:
            assert wait_for(lambda: _answers(client), 10), "the firmware's server did not answer"
            yield url, token, client
    finally:
        process.terminate()
        process.wait(timeout=10)
        log.close()


def _answers(client):
    try:
        return client.get("/api/status").status_code == 200
    except httpx.TransportError:
        return False


@pytest.fixture
def page(board, tmp_path):
    """The firmware's panel in a fresh chromium, logged in with the bundle's token."""
    if not os.path.exists(CHROMIUM):
        unavailable("Debian chromium not found at " + CHROMIUM)
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        unavailable("the playwright python package is not installed")
    url, token, _ = board
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(str(tmp_path / "profile"), executable_path=CHROMIUM,
                                                                headless=True, args=ARGS)
        shown = context.new_page()
        errors = []
        shown.on("pageerror", lambda error: errors.append(str(error)))
        shown.goto(url)
        shown.fill("#token", token)
        shown.click("#login button")
        shown.wait_for_selector("#link:text('online')", timeout=10000)
        yield shown
        context.close()
    assert not errors, errors


def test_serve_robot_drives_the_firmware_under_sitl_and_records_it(board, tmp_path):
    """`flipwalker serve --robot URL --log DIR` over the firmware under SITL, as over a robot: a command goes
    through to the firmware (its own status shows the leg moved), and the MCAP holds the robot's telemetry."""
    import math
    import signal

    from mcap_read import read_mcap

    from flipwalker.recording.topics import TWIN_ONLY
    from flipwalker.server import launch

    url, token, client = board
    process, served = launch.serve("--robot", url, "--robot-token", token, "--token", PROXY_TOKEN,
                                   "--log", str(tmp_path / "logs"))
    try:
        with httpx.Client(base_url=served, headers={"Authorization": "Bearer " + PROXY_TOKEN}, timeout=10) as proxy:
            record = proxy.post("/api/command", json={"cmd": "leg", "segment": "b", "angle": -40}).json()
            assert record["status"] in ("running", "done"), record
            assert wait_for(lambda: abs(client.get("/api/status").json()["legs"]["b"] + 40) < 0.5, 10)
            time.sleep(1.5)  # the robot's telemetry comes at 2 Hz: a record or two of the bent leg for the MCAP
            back = proxy.post("/api/command", json={"cmd": "leg", "segment": "b", "angle": 0, "lease": record["lease"]})
            assert back.status_code == 202, back.text
            assert wait_for(lambda: abs(proxy.get("/api/status").json()["legs"]["b"]) < 0.5, 10)
            proxy.post("/api/command", json={"cmd": "release", "lease": record["lease"]})  # the panel's turn next
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=20) in (0, 130)
    finally:
        process.kill()
    (path,) = (tmp_path / "logs").glob("*.mcap")
    summary, _, decoded, _ = read_mcap(path)
    assert not set(TWIN_ONLY) & {c.topic for c in summary.channels.values()}  # a robot's recording: no truth
    bent = min(j.position for proto in decoded["/legs"] for j in proto.joints if j.name == "b")
    assert bent == pytest.approx(math.radians(-40), abs=0.02)


def test_the_firmwares_panel_flips_the_twin_forward_and_latches_the_estop(board, page):
    client = board[2]
    page.fill("#steps", "4")
    page.click("button[data-cmd=flip_forward]")
    page.wait_for_selector("#mode:text('flipping')", timeout=5000)
    page.wait_for_selector("#log li:first-child:text('done')", timeout=30000)
    after = client.get("/api/status").json()
    assert after["mode"] == "idle" and after["config"]["pose"] == "flat", after
    # a cycle flips each segment over the other twice: about two segment lengths (run flat: 0.49 m on L)
    assert 1.5 * MODEL_L.segment_length < after["odom"]["x"] < 2.5 * MODEL_L.segment_length, after["odom"]
    for segment in "ab":  # the chips read the twin lying flat again: 1 g up
        assert abs(after["imu"][segment]["acc"][2] - 9.81) < 0.5, after["imu"]

    page.click("button[data-cmd=flip_forward]")
    page.wait_for_selector("#mode:text('flipping')", timeout=5000)
    page.click("#estop")
    page.wait_for_selector("#mode:text('E-STOP latched')", timeout=5000)
    latched = client.get("/api/status").json()
    assert latched["estop"] is True and latched["current"] is None and latched["queue"] == 0, latched
    assert latched["wheels"] == {"left": 0.0, "right": 0.0}
    time.sleep(0.5)  # nothing to wait for: the legs are given the time to sag, and must not
    assert client.get("/api/status").json()["legs"] == pytest.approx(latched["legs"], abs=0.5)  # servos hold
    page.click("button[data-cmd=flip_forward]")  # refused while latched: nothing moves
    page.wait_for_selector("#log li:first-child:text('emergency stop')", timeout=5000)
    assert client.get("/api/status").json()["current"] is None
    page.click("button[data-cmd=clear]")
    assert wait_for(lambda: client.get("/api/status").json()["estop"] is False, 5)
