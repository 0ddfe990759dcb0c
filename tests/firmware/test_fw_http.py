"""The firmware over a real socket: microdot's own server on CPython (the fake board, the real clock and the
50 Hz control loop), driven with httpx, and `flipwalker serve --robot` forwarding the same API to it.
CPython only (threads, sockets)."""

import asyncio
import socket
import threading
import time

import httpx
import pytest

import fake_machine
import main
from flipwalker import protocol
from fw_support import AUTH, PANEL, TOKEN, board, settings


@pytest.fixture(scope="module")
def robot():
    """The firmware serving on 127.0.0.1:<free port> in a thread; yields (url, settings)."""
    board(real_time=True)
    cfg = settings()
    app, controller = main.build(cfg, PANEL)
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    loop = asyncio.new_event_loop()

    async def serve():
        loop_task = asyncio.create_task(main.control_loop(controller, cfg["gait_hz"]))
        await app.start_server(host="127.0.0.1", port=port)
        loop_task.cancel()

    thread = threading.Thread(target=loop.run_until_complete, args=(serve(),), daemon=True)
    thread.start()
    url = "http://127.0.0.1:%d" % port
    for _ in range(100):
        try:
            httpx.get(url + "/", timeout=1)
            break
        except httpx.TransportError:
            time.sleep(0.05)
    yield url, cfg
    loop.call_soon_threadsafe(app.shutdown)
    thread.join(5)


def test_the_api_over_a_real_socket(robot):
    url, cfg = robot
    assert httpx.get(url + "/api/status").status_code == 401
    status = httpx.get(url + "/api/status", headers=AUTH)
    assert status.status_code == 200 and sorted(status.json()) == sorted(protocol.TELEMETRY_FIELDS)
    assert httpx.get(url + "/").headers["content-type"].startswith("text/html")
    bad = httpx.post(url + "/api/command", headers=AUTH, content=b"{nope")
    assert bad.status_code == 400 and "malformed JSON" in bad.json()["error"]
    big = httpx.post(url + "/api/command", headers=AUTH, content=b" " * (protocol.MAX_BODY_BYTES + 1))
    assert big.status_code == 413
    refused = httpx.post(url + "/api/command", headers=AUTH, json={"cmd": "leg", "segment": "a", "angle": 150})
    assert refused.status_code == 400 and "out of range" in refused.json()["reason"]


def test_the_deadman_stops_a_drive_in_real_time(robot):
    url, cfg = robot
    left = fake_machine.pwms[cfg["motors"]["left"]["pwm"]]
    start = time.monotonic()
    record = httpx.post(url + "/api/command", headers=AUTH, json={"cmd": "drive", "left": 0.5, "right": 0.5,
                                                                  "duration": 0.3}).json()
    assert record["status"] == protocol.RUNNING
    time.sleep(0.15)
    assert left.duty_u16() == 32768
    while left.duty_u16() and time.monotonic() - start < 2.0:
        time.sleep(0.01)
    stopped = time.monotonic() - start
    assert left.duty_u16() == 0 and 0.25 < stopped < 1.0, stopped  # 0.3 s plus a few ticks on a busy machine
    outcome = httpx.get(url + "/api/command/%d" % record["id"], headers=AUTH).json()
    assert outcome["status"] == protocol.DONE


def test_serve_with_robot_forwards_the_same_api(robot):
    from live_server import LiveServer

    from flipwalker.server.app import create_app
    from flipwalker.server.backends import RobotBackend

    url, cfg = robot
    proxy_auth = {"Authorization": "Bearer proxy-token-9"}
    with LiveServer(create_app(RobotBackend(url, TOKEN), "proxy-token-9")) as live, \
            httpx.Client(base_url=live.url, timeout=10) as proxy:
        assert sorted(proxy.get("/api/status", headers=proxy_auth).json()) == sorted(protocol.TELEMETRY_FIELDS)
        record = proxy.post("/api/command", headers=proxy_auth, json={"cmd": "leg", "segment": "b", "angle": 30})
        assert record.status_code == 202, record.text
        time.sleep(0.5)
        outcome = proxy.get("/api/command/%d" % record.json()["id"], headers=proxy_auth).json()
        assert outcome["status"] == protocol.DONE, outcome
        pwm = fake_machine.pwms[cfg["servos"]["b"]["pin"]]
        assert abs(pwm.pulse_us() - (1500 + 2000 * 30 / 270)) < 0.4
        refused = proxy.post("/api/command", headers=proxy_auth, json={"cmd": "drive", "left": 2, "right": 0})
        assert refused.status_code == 400 and "out of range" in refused.json()["reason"]
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "estop"}).status_code == 200
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "step"}).status_code == 409
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "clear"}).status_code == 200
