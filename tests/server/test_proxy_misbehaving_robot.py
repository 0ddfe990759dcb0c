"""`serve --robot URL` against a robot that misbehaves: whatever it answers, the panel gets the robot's JSON
as it came or a 502 that says why, never a 500 or a dropped connection, and a huge answer is not buffered."""

import http.server
import json
import threading

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, settings

from flipwalker.server.app import create_app
from flipwalker.server.backends import MAX_REPLY_BYTES, RobotBackend
from live_server import LiveServer

TOKEN = "proxy-token"


class Misbehaving(http.server.BaseHTTPRequestHandler):
    """A robot whose answer is whatever the test put in `reply` (a body generator for the huge one)."""

    reply = (200, b"{}")
    sent = [0]

    def _answer(self):
        code, body = self.reply
        self.send_response_only(code)
        self.send_header("Content-Type", "application/json")
        if callable(body):
            self.send_header("Transfer-Encoding", "chunked")
            self.end_headers()
            try:
                for chunk in body():
                    self.wfile.write(b"%x\r\n%s\r\n" % (len(chunk), chunk))
                    self.sent[0] += len(chunk)
                self.wfile.write(b"0\r\n\r\n")
            except (BrokenPipeError, ConnectionResetError):
                pass  # the proxy stopped reading: what it should do
            return
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    do_GET = do_POST = _answer

    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def robot():
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Misbehaving)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    with LiveServer(create_app(RobotBackend("http://127.0.0.1:%d" % server.server_port, "t", timeout=5.0), TOKEN)) as proxy:
        with httpx.Client(base_url=proxy.url, headers={"Authorization": "Bearer " + TOKEN}, timeout=20) as client:
            yield client
    server.shutdown()


def huge():
    yield b'{"error": "'
    for _ in range(200 * 1024):  # 200 MB of one string
        yield b"x" * 1024


@pytest.mark.parametrize("code, body, why", [
    (200, b'{"battery_v": NaN}', "NaN is not JSON"),
    (200, b'{"battery_v": 1e999}', "out of a float's range"),
    (202, b"[" * 5000 + b"]" * 5000, "nesting too deep"),
    (200, json.dumps({"a": [[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]}).encode(), "nested over 16 deep"),
    (401, b'["no"]', "no object"),
    (401, b'{"nope": 1}', "no reason given"),
    (999, b'{"status": "done"}', "HTTP 999, which its firmware never sends"),
    (500, b'{"error": "internal"}', "HTTP 500"),
    (200, b"\xff\xfe", "non-JSON"),
    (200, b"", "non-JSON"),
])
def test_a_bad_answer_is_a_502_with_its_reason(robot, code, body, why):
    Misbehaving.reply = (code, body)
    for method, path in (("GET", "/api/status"), ("POST", "/api/command"), ("GET", "/api/command/3")):
        response = robot.request(method, path, json={"cmd": "estop"})
        assert response.status_code == 502, (path, response.text)
        assert why in response.json()["error"]


def test_a_huge_answer_is_cut_off_not_buffered(robot):
    Misbehaving.reply, Misbehaving.sent[0] = (200, huge), 0
    response = robot.post("/api/command", json={"cmd": "estop"})
    assert response.status_code == 502 and "over %d bytes" % MAX_REPLY_BYTES in response.json()["error"]
    assert Misbehaving.sent[0] < 64 * 1024 * 1024  # the robot stopped being read long before its 200 MB


def test_a_good_answer_passes_as_it_came(robot):
    Misbehaving.reply = (409, b'{"id": 4, "status": "refused", "reason": "the lease is held"}')
    response = robot.post("/api/command", json={"cmd": "stop"})
    assert response.status_code == 409 and response.json()["reason"] == "the lease is held"


BAD = [(200, b'{"battery_v": NaN}'), (202, b"[" * 3000), (401, b"[1]"), (999, b"{}"), (500, b'{"error": "x"}'),
       (200, b"\xff"), (409, b'{"id": 1, "status": "refused", "reason": "held"}'), (200, b'{"status": "done"}')]
SPEC = create_app(RobotBackend("http://127.0.0.1:9", "t"), TOKEN).openapi()
schema = schemathesis.openapi.from_dict(SPEC)
schema.config.generation.update(modes=list(schemathesis.GenerationMode), deterministic=True, max_examples=25)
_turn = [0]


@schema.parametrize()
@settings(max_examples=25, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
def test_the_openapi_fuzz_through_a_misbehaving_robot_finds_no_500(case, robot):
    """Every operation of the proxy's spec, valid inputs and not, while the robot answers each with the next
    of BAD in turn: the answer is the robot's, a 4xx of our own, or a 502 that says why."""
    Misbehaving.reply = BAD[_turn[0] % len(BAD)]
    _turn[0] += 1
    headers = {"Authorization": "Bearer " + TOKEN}
    if case.path in ("/stream", "/api/events"):  # endless on a robot that streams: read the head, close
        with httpx.stream(case.method, str(robot.base_url) + case.formatted_path, params=case.query,
                          headers=headers, timeout=10) as response:
            assert response.status_code != 500 and response.status_code < 600, (case.path, response.status_code)
        return
    response = case.call(base_url=str(robot.base_url), headers=headers, timeout=10)
    assert response.status_code != 500 and response.status_code < 600, (case.method, case.path, response.text[:300])
    if response.status_code >= 400:
        body = response.json()
        assert body.get("error") or body.get("reason"), body
