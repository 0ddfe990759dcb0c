"""The firmware over a real socket: microdot's own server on CPython (the fake board, the real clock, the
50 Hz control loop feeding the fake watchdog, and a thread that plays the kinematic flips to the fake IMUs),
driven with httpx and by `flipwalker serve --robot` forwarding the same API. CPython only (threads, sockets,
processes). What a killed client leaves behind is among the contracts both bodies keep (test_both_bodies.py)."""

import socket
import time

import httpx
import pytest

import fake_machine
import main
from flipwalker import protocol
from fw_served import served_firmware
from fw_support import AUTH, TOKEN
from polling import wait_for

SERVED = {}  # the app the robot fixture serves, for a test that sets its limits back to the shipped ones


@pytest.fixture(scope="module")
def robot():
    """The firmware serving on 127.0.0.1:<free port> in a thread (fw_served.py), with short limits for the
    test of the limits; yields (url, settings, controller, flips)."""
    with served_firmware(read_timeout_s=0.5, max_connections=4) as served:
        SERVED["app"] = served.app
        yield served.url, served.cfg, served.controller, served.flips


def test_the_api_over_a_real_socket(robot):
    url, cfg, controller, _ = robot
    assert httpx.get(url + "/api/status").status_code == 401
    status = httpx.get(url + "/api/status", headers=AUTH)
    assert status.status_code == 200 and sorted(status.json()) == sorted(protocol.TELEMETRY_FIELDS)
    assert httpx.get(url + "/").headers["content-type"].startswith("text/html")
    as_json = dict(AUTH, **{"Content-Type": "application/json"})
    bad = httpx.post(url + "/api/command", headers=as_json, content=b"{nope")
    assert bad.status_code == 400 and "malformed JSON" in bad.json()["error"]
    big = httpx.post(url + "/api/command", headers=as_json, content=b" " * (protocol.MAX_BODY_BYTES + 1))
    assert big.status_code == 413
    refused = httpx.post(url + "/api/command", headers=AUTH, json={"cmd": "leg", "segment": "a", "angle": 150})
    assert refused.status_code == 400 and "out of range" in refused.json()["reason"]
    form = httpx.post(url + "/api/command", headers=AUTH, data={"cmd": "estop"})  # what a cross-site form sends
    assert form.status_code == 415 and controller.telemetry()["estop"] is False
    twice = httpx.post(url + "/api/command", headers=as_json, content=b'{"cmd": "stop", "cmd": "estop"}')
    assert twice.status_code == 400 and "appears twice" in twice.json()["error"]
    huge = httpx.post(url + "/api/command", headers=as_json,
                      content=b'{"cmd": "turn", "speed": 1%s}' % (b"0" * 400))
    assert huge.status_code == 400 and "finite number" in huge.json()["reason"]
    rebound = httpx.get(url + "/api/status", headers=dict(AUTH, Host="attacker.example"))
    assert rebound.status_code == 403 and "not served here" in rebound.json()["error"]
    cross = httpx.post(url + "/api/command", headers=dict(as_json, Origin="http://attacker.example"),
                       content=b'{"cmd": "estop"}')
    assert cross.status_code == 403 and controller.telemetry()["estop"] is False


# A killed client's drive stops within the deadman, and its flip sequence at the end of the flip in the air:
# contracts both bodies keep, written once in tests/contracts.py and run over both by test_both_bodies.py.


def test_the_watchdog_is_fed_by_the_running_loop(robot):
    wdt = fake_machine.watchdogs[0]
    fed = wdt.feeds
    assert wait_for(lambda: wdt.feeds - fed >= 5, 0.3, 0.01), wdt.feeds - fed  # 50 Hz: 15 in 0.3 s
    assert not wdt.expired() and wdt.timeout == main.WDT_MS


def test_half_sent_requests_are_cut_after_the_read_timeout_and_the_oldest_makes_room(robot):
    url = robot[0]
    port = int(url.rsplit(":", 1)[1])
    slow = []
    for _ in range(4):
        sock = socket.create_connection(("127.0.0.1", port))
        sock.sendall(b"GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # never the blank line
        slow.append(sock)
        time.sleep(0.02)  # one at a time, so the server takes them in this order (nothing tells when it has)
    time.sleep(0.1)  # for the last to be taken: the panel's request after it is the test (it drops the third)
    assert httpx.get(url + "/", timeout=2).status_code == 200  # every place was taken: the oldest made room
    started = time.monotonic()
    answers = []
    for sock in slow:
        sock.settimeout(3)
        answer = b""
        while True:
            chunk = sock.recv(4096)
            if not chunk:
                break
            answer += chunk
        answers.append(answer)
        sock.close()
    # connections without the token hold at most half the places (2 of 4 here): the third dropped the first,
    # the fourth the second, the panel's request the third, each unanswered; the last one times out
    assert answers[:3] == [b"", b"", b""], answers
    for answer in answers[3:]:
        assert answer.startswith(b"HTTP/1.0 408") and b"did not arrive whole" in answer, answer
    assert time.monotonic() - started < 1.0
    assert httpx.get(url + "/", timeout=2).status_code == 200


def test_a_newcomer_is_refused_only_when_every_place_holds_the_token(robot):
    url = robot[0]
    streams = [httpx.stream("GET", url + "/api/events", params={"token": TOKEN}, timeout=5) for _ in range(4)]
    try:
        for stream in streams:
            assert stream.__enter__().status_code == 200
        full = httpx.get(url + "/", timeout=2)
        assert full.status_code == 503 and "all with the token" in full.json()["error"]
    finally:
        for stream in streams:
            stream.__exit__(None, None, None)
    assert wait_for(lambda: httpx.get(url + "/", timeout=2).status_code == 200, 3)


def test_an_estop_over_a_new_connection_latches_under_400_connections_without_the_token(robot):
    """The shipped cap (6 connections): a stranger's 200 idle sockets and 200 `GET /panel.js` loops, and
    each e-stop still latches within 1 s, the clear after it too."""
    import app as firmware_app
    from flood import TRIES, WITHIN_S, command, estop, flood

    url, _, controller, _ = robot
    port = int(url.rsplit(":", 1)[1])
    served = SERVED["app"]
    limits = served.read_timeout_s, served.max_connections
    served.read_timeout_s, served.max_connections = protocol.READ_TIMEOUT_S, firmware_app.MAX_CONNECTIONS
    results = []
    try:
        with flood(port, 200, 200) as attack:
            for _ in range(TRIES):
                code, seconds = estop(port, TOKEN)
                latched = controller.telemetry()["estop"]
                cleared, _, record = command(port, TOKEN, {"cmd": "clear"})
                if record and "lease" in record:
                    command(port, TOKEN, {"cmd": "release", "lease": record["lease"]})
                results.append((code, latched, round(seconds, 3), cleared))
    finally:
        served.read_timeout_s, served.max_connections = limits
    print("e-stops under the flood (code, latched, s, clear's code):", results, "flood connections:", attack.opened)
    assert all(code == 200 and latched and s < WITHIN_S and cleared == 200 for code, latched, s, cleared in results), results
    assert attack.opened > 400 and not controller.telemetry()["estop"]


def test_serve_with_robot_forwards_the_same_api(robot):
    from live_server import LiveServer, final_record

    from flipwalker.server.app import create_app
    from flipwalker.server.backends import RobotBackend

    url = robot[0]
    cfg = robot[1]
    proxy_auth = {"Authorization": "Bearer proxy-token-9"}
    with LiveServer(create_app(RobotBackend(url, TOKEN), "proxy-token-9")) as live, \
            httpx.Client(base_url=live.url, headers=proxy_auth, timeout=10) as proxy:
        assert sorted(proxy.get("/api/status", headers=proxy_auth).json()) == sorted(protocol.TELEMETRY_FIELDS)
        record = proxy.post("/api/command", headers=proxy_auth, json={"cmd": "leg", "segment": "b", "angle": 30})
        assert record.status_code == 202, record.text
        lease = record.json()["lease"]  # the robot's lease, through the proxy
        outcome = final_record(proxy, record.json()["id"], 5)
        assert outcome["status"] == protocol.DONE, outcome
        pwm = fake_machine.pwms[cfg["servos"]["b"]["pin"]]
        assert abs(pwm.high_us() - (1500 + 2000 * 30 / 270)) < 0.4
        refused = proxy.post("/api/command", headers=proxy_auth, json={"cmd": "drive", "left": 2, "right": 0})
        assert refused.status_code == 400 and "out of range" in refused.json()["reason"]
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "estop"}).status_code == 200
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "step", "lease": lease}).status_code == 409
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "clear", "lease": lease}).status_code == 200
        assert proxy.post("/api/command", headers=proxy_auth, json={"cmd": "release", "lease": lease}).status_code == 200


def test_serve_robot_log_records_the_robots_telemetry_and_commands(robot, tmp_path):
    """`serve --robot URL --log DIR`: the robot's telemetry (its open-loop leg estimate, IMUs, battery) and the
    commands forwarded to it, in an MCAP with no twin topics; what the telemetry lacks is NaN, not a guess."""
    import json
    import math

    from live_server import LiveServer
    from mcap_read import read_mcap

    from flipwalker.recording import open_recorder
    from flipwalker.recording.topics import TOPICS, TWIN_ONLY
    from flipwalker.server.app import create_app
    from flipwalker.server.backends import RobotBackend

    path = tmp_path / "robot.mcap"
    recorder, notes = open_recorder(mcap=path), []
    note = recorder.note

    def noted(level, text):  # what the server notes on /commands, seen as it is noted
        notes.append(text)
        note(level, text)

    recorder.note = noted
    backend = RobotBackend(robot[0], TOKEN, recorder=recorder)
    proxy_auth = {"Authorization": "Bearer proxy-token-9"}
    with LiveServer(create_app(backend, "proxy-token-9")) as live, \
            httpx.Client(base_url=live.url, headers=proxy_auth, timeout=10) as proxy:
        record = proxy.post("/api/command", json={"cmd": "leg", "segment": "b", "angle": -40}).json()
        assert record["status"] == "running", record
        assert wait_for(lambda: abs(proxy.get("/api/status").json()["legs"]["b"] + 40) < 0.5, 5)
        assert wait_for(lambda: "#%d leg: done" % record["id"] in notes, 5)  # the recording asked for its outcome
        frames = backend.recorder.frames
        assert wait_for(lambda: backend.recorder.frames > frames, 5)  # a record from after it (2 Hz here)
        proxy.post("/api/command", json={"cmd": "release", "lease": record["lease"]})
    assert backend.recording_error is None
    summary, messages, decoded, _ = read_mcap(path)
    assert sorted(c.topic for c in summary.channels.values()) == sorted(set(TOPICS) - set(TWIN_ONLY))
    assert len(messages["/battery"]) >= 2
    legs = [{j.name: j.position for j in proto.joints} for proto in decoded["/legs"]]
    assert legs[-1]["b"] == pytest.approx(math.radians(-40), abs=0.01) and abs(legs[-1]["a"]) < 0.01
    targets = {j.name: j.position for j in decoded["/legs/target"][-1].joints}
    assert all(math.isnan(v) for v in targets.values())  # the telemetry does not carry the targets
    wheels = json.loads(messages["/wheels"][-1][1].data)
    assert wheels["duty"] == {"left": None, "right": None} and wheels["speed"] == {"left": 0.0, "right": 0.0}
    battery = json.loads(messages["/battery"][-1][1].data)
    assert battery["voltage"] > 3.0 and battery["power"] == pytest.approx(battery["voltage"] * battery["current"])
    logs = [proto.message for proto in decoded["/commands"]]
    assert "#%d leg segment=b angle=-40: running" % record["id"] in logs
    assert "#%d leg: done" % record["id"] in logs
    stamps = [m.log_time for _, m in messages["/legs"]]
    assert len(set(stamps)) == len(stamps)  # one frame per telemetry record
