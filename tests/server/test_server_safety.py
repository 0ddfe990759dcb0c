"""The served twin as a stranger meets it: one driver at a time, an e-stop that outlives a restart, and every
odd request refused with its 4xx. Real servers, real sockets. (The deadman that outlives a killed client is
one of the contracts both bodies keep: tests/contracts.py, run over both by tests/firmware/test_both_bodies.py.)"""

import json
import socket
import time

import httpx
import pytest

from flipwalker import gate, protocol
from flipwalker.server.app import create_app
from flipwalker.server.backends import RobotBackend, TwinBackend
from live_server import AUTH, TOKEN, Driver, LiveServer
from polling import wait_for

JSON = {"Content-Type": "application/json"}


def record_of(client, command_id):
    return client.get("/api/command/%d" % command_id).json()


# -- motion only while someone is there (the deadman's contracts: tests/contracts.py) ---------------------


def test_a_second_client_cannot_drive_or_clear_while_the_lease_is_held(live, runner):
    with httpx.Client(base_url=live.url, headers=AUTH, timeout=10) as one, \
            httpx.Client(base_url=live.url, headers=AUTH, timeout=10) as two:
        first, second = Driver(one), Driver(two)
        try:
            took = first.command({"cmd": "leg", "segment": "a", "angle": 20})
            assert took.status_code == 202 and first.lease
            lease = one.get("/api/status").json()["lease"]
            assert lease["tag"] == first.lease[:4] and lease["holder"] == "127.0.0.1"
            assert 0 < lease["expires_s"] <= protocol.LEASE_IDLE_S
            for body in ({"cmd": "drive", "left": 1, "right": 1}, {"cmd": "clear"},
                         {"cmd": "flip_forward", "lease": "not-" + first.lease}):
                refused = second.command(body)
                assert refused.status_code == 409 and "lease held by" in refused.json()["reason"], refused.text
            assert second.lease is None
            assert second.command({"cmd": "estop"}).status_code == 200  # no lease needed: latches for all
            assert second.command({"cmd": "clear"}).status_code == 409  # ...but only the holder clears it
            assert one.get("/api/status").json()["estop"] is True
            assert first.command({"cmd": "clear"}).status_code == 200
            first.close()  # released: free for the next client
            assert one.get("/api/status").json()["lease"] is None
            took = second.command({"cmd": "leg", "segment": "a", "angle": 0})
            assert took.status_code == 202 and second.lease and second.lease != first.lease
        finally:
            first.close()
            second.close()


# -- the API refuses bad requests with 4xx, never 500 --------------------------------------------------------


@pytest.mark.parametrize("content_type", [None, "text/plain", "application/x-www-form-urlencoded",
                                          "multipart/form-data; boundary=x", "application/json; charset=latin-1",
                                          "application/jsonx"])
def test_a_command_that_is_not_json_is_415_and_runs_nothing(client, content_type):
    headers = {} if content_type is None else {"Content-Type": content_type}
    body = json.dumps({"cmd": "drive", "left": 1, "right": 1, "lease": client.lease})
    response = client.post("/api/command", content=body, headers=headers)
    assert response.status_code == 415 and "application/json" in response.json()["error"]
    time.sleep(0.1)  # nothing to wait for: a drive wrongly taken is given the time to show, and must not
    after = client.get("/api/status").json()
    assert after["current"] is None and abs(after["wheels"]["left"]) < 0.2, after
    assert client.post("/api/command", content=body, headers={"Content-Type": "application/json; charset=UTF-8"}
                       ).status_code == 202


@pytest.mark.parametrize("raw,words", [
    (b'{"cmd": "stop", "cmd": "drive"}', "appears twice"),
    (b'{"cmd": "drive", "left": 0, "right": 0, "\\u006ceft": 1}', "appears twice"),
    (b'{"cmd": "stop", "x": {"a": 1, "a": 2}}', "appears twice"),
    (b'{"\\ud800": 1, "cmd": "stop"}', "surrogate"),
    (b'{"cmd": "step", "direction": "\\udfff"}', "surrogate"),
    (b'{"cmd": "stop"}\xff', "not UTF-8"),
    (b'\xfe\xff\x00{', "not UTF-8"),
])
def test_duplicate_keys_lone_surrogates_and_bytes_that_are_not_utf8_are_400(client, raw, words):
    response = client.post("/api/command", content=raw, headers=JSON)
    assert response.status_code == 400, response.text
    assert response.json()["error"].startswith("malformed JSON") and words in response.json()["error"]


@pytest.mark.parametrize("argument", ["left", "right"])
def test_numbers_beyond_float_range_are_400_and_their_record_is_final(client, argument):
    body = {"cmd": "drive", "left": 0.1, "right": 0.1, "lease": client.lease}
    raw = json.dumps(body).replace('"%s": 0.1' % argument, '"%s": %s' % (argument, "9" * 400))
    response = client.post("/api/command", content=raw, headers=JSON)
    record = response.json()
    assert response.status_code == 400 and "finite number" in record["reason"] and len(record["reason"]) < 200
    assert record_of(client, record["id"])["status"] == "rejected"  # never left "queued"
    for huge in ("1e999", "-1e999"):
        raw = json.dumps(body).replace('"left": 0.1', '"left": ' + huge)
        assert client.post("/api/command", content=raw, headers=JSON).status_code == 400
    assert client.command({"cmd": "leg", "segment": "a", "angle": 10}).status_code == 202


def test_a_bad_reset_seed_is_refused_and_later_resets_still_work(client):
    for seed in ("-1", str(2 ** 32), "1e3", "x" * 500):
        response = client.post("/api/twin/reset", params={"seed": seed})
        assert response.status_code == 422 and "seed" in response.json()["error"], (seed, response.text)
    assert client.post("/api/twin/reset", params={"seed": 7}).json() == {"reset": True, "seed": 7}
    assert client.post("/api/twin/reset").status_code == 200


@pytest.mark.parametrize("host,code", [("evil.example", 403), ("127.0.0.1.nip.io:8000", 403), ("localhost:1", 200),
                                       ("127.0.0.1:80", 200), ("[::1]:8000", 200), ("192.168.4.1", 200)])
def test_only_loopback_ip_literals_and_given_names_are_served(live, host, code):
    for path in ("/", "/api/status"):
        response = httpx.get(live.url + path, headers={**AUTH, "Host": host})
        assert response.status_code == code, (host, path, response.text)
        if code == 403:
            assert "not served here" in response.json()["error"]


def test_a_given_name_is_served():
    app = create_app(RobotBackend("http://127.0.0.1:9", TOKEN, timeout=0.5), TOKEN, names=["robot.lab"])
    with LiveServer(app) as server:
        assert httpx.get(server.url + "/", headers={"Host": "ROBOT.lab:8000"}).status_code == 200
        assert httpx.get(server.url + "/", headers={"Host": "other.lab"}).status_code == 403


@pytest.mark.parametrize("origin,code", [("http://evil.example", 403), ("null", 403), ("http://127.0.0.1:1", 403),
                                         ("file://", 403), (None, 202), ("same", 202)])
def test_a_command_from_another_origin_is_403(client, live, origin, code):
    headers = dict(JSON)
    if origin is not None:
        headers["Origin"] = live.url if origin == "same" else origin
    body = json.dumps({"cmd": "leg", "segment": "b", "angle": 5, "lease": client.lease})
    response = client.post("/api/command", content=body, headers=headers)
    assert response.status_code == code, (origin, response.text)


def test_wrong_tokens_from_many_addresses_lock_out_strangers_but_not_the_operator():
    guard = gate.Gate(TOKEN, limit=10, limit_all=5, lockout_s=30.0)

    def ask(address, token, now):
        refused = guard.refused("/api/command", "127.0.0.1", None, None, token, address, now)
        return 200 if refused is None else refused[0]

    assert ask("10.0.0.1", TOKEN, 0.0) == 200  # the operator, before the guessing
    codes = [ask("10.0.1.%d" % k, "guess-%d" % k, 1.0 + k) for k in range(6)]  # one guess per address
    assert codes == [401] * 5 + [429], codes  # the fifth guess in all locks out every stranger
    assert ask("10.0.2.1", TOKEN, 7.0) == 429  # even with the right token: a guess must not be told apart
    assert ask("10.0.0.1", TOKEN, 7.0) == 200  # the operator's e-stop still gets in
    assert ask("10.0.2.1", TOKEN, 36.0) == 200  # after the lockout


def test_repeated_wrong_tokens_get_429_even_with_the_right_token_until_the_lockout_ends():
    guard = gate.Gate(TOKEN, lockout_s=1.0)  # the shipped limit, a short lockout
    with LiveServer(create_app(RobotBackend("http://127.0.0.1:9", TOKEN, timeout=0.5), TOKEN, gate=guard)) as server:
        codes = [httpx.get(server.url + "/api/status", params={"token": "guess-%d" % k}).status_code
                 for k in range(protocol.WRONG_TOKENS + 2)]
        assert codes == [401] * protocol.WRONG_TOKENS + [429, 429], codes
        locked = httpx.get(server.url + "/api/status", headers=AUTH)
        assert locked.status_code == 429 and "too many wrong tokens" in locked.json()["error"]
        assert int(locked.headers["Retry-After"]) >= 1
        assert httpx.get(server.url + "/api/status").status_code == 429
        assert httpx.get(server.url + "/").status_code == 200  # the panel itself needs no token
        time.sleep(1.1)  # the lockout's second passes: its length is the test (a poll would pass a longer one)
        assert httpx.get(server.url + "/api/status", headers=AUTH).status_code == 502  # past the gate: no robot


def test_a_half_sent_request_is_cut_after_the_read_timeout_and_connections_are_capped():
    app = create_app(RobotBackend("http://127.0.0.1:9", TOKEN, timeout=0.5), TOKEN)
    with LiveServer(app, read_timeout_s=0.5, max_connections=4) as server:
        port = int(server.url.rsplit(":", 1)[1])
        slow = []
        for _ in range(4):
            sock = socket.create_connection(("127.0.0.1", port))
            sock.sendall(b"POST /api/command HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer %s\r\n"
                         b"Content-Type: application/json\r\nContent-Length: 50\r\n\r\n{\"cmd\"" % TOKEN.encode())
            slow.append(sock)
        full = wait_for(lambda: (answer := httpx.get(server.url + "/", timeout=2)).status_code == 503 and answer, 2)
        assert full and "too many connections" in full.json()["error"]
        started = time.monotonic()
        for sock in slow:
            sock.settimeout(3)
            answer = sock.recv(4096)
            assert answer.startswith(b"HTTP/1.1 408"), answer
            assert sock.recv(4096) == b""  # and closed
            sock.close()
        assert time.monotonic() - started < 1.0
        assert httpx.get(server.url + "/", timeout=2).status_code == 200  # free again
        idle = socket.create_connection(("127.0.0.1", port))  # connects and says nothing at all
        idle.settimeout(3)
        assert idle.recv(4096).startswith(b"HTTP/1.1 408") and idle.recv(4096) == b""
        idle.close()


@pytest.mark.filterwarnings("ignore::pytest.PytestUnhandledThreadExceptionWarning")  # the thread we end
def test_commands_are_503_while_the_twin_is_unhealthy_but_stop_and_estop_are_taken():
    from flipwalker.design.params import MODEL_S
    from flipwalker.server.runner import TwinRunner

    runner = TwinRunner.build(MODEL_S, seed=1).start()
    step = runner.twin.step
    with LiveServer(create_app(TwinBackend(runner), TOKEN)) as server, \
            httpx.Client(base_url=server.url, headers=AUTH, timeout=10) as http:
        driver = Driver(http)
        assert driver.command({"cmd": "leg", "segment": "a", "angle": 10}).status_code == 202

        def failing(n=1):
            raise RuntimeError("a bug in the physics step")

        runner.twin.step = failing  # every tick fails: the loop goes on, but nothing moves
        assert wait_for(lambda: http.get("/api/twin").json()["trouble"], 5)
        assert http.get("/api/twin").json()["healthy"] is False
        refused = driver.command({"cmd": "leg", "segment": "a", "angle": 20})
        assert refused.status_code == 503 and "fails at every step" in refused.json()["error"]
        assert driver.command({"cmd": "stop"}).status_code == 200
        runner.twin.step = step
        assert wait_for(lambda: http.get("/api/twin").json()["trouble"] is None, 5)
        assert driver.command({"cmd": "leg", "segment": "a", "angle": 20}).status_code == 202

        def dying(n=1):
            raise SystemExit("the physics thread ends")

        runner.twin.step = dying
        assert wait_for(lambda: not runner.alive, 5)
        state = http.get("/api/twin").json()
        assert state["healthy"] is False and "stopped" in state["trouble"]
        for body in ({"cmd": "leg", "segment": "a", "angle": 0}, {"cmd": "clear"}, {"cmd": "keepalive"}):
            refused = driver.command(body)
            assert refused.status_code == 503 and "physics loop has stopped" in refused.json()["error"], body
        assert driver.command({"cmd": "estop"}).status_code == 200
        assert http.get("/api/status").json()["estop"] is True
        driver.close()


# -- what outlives a restart -------------------------------------------------------------------------------------


def test_the_estop_and_the_command_ids_survive_a_restart_of_serve(tmp_path):
    from flipwalker.server import launch

    state = tmp_path / "state.json"
    ids = []
    for restart in range(2):
        process, url = launch.serve("--token", TOKEN, "--model", "S", "--state", str(state))
        try:
            with httpx.Client(base_url=url, headers=AUTH, timeout=10) as http:
                if restart == 0:
                    ids.append(http.post("/api/command", json={"cmd": "stop"}).json()["id"])
                    assert http.post("/api/command", json={"cmd": "estop"}).status_code == 200
                    ids.append(http.post("/api/command", json={"cmd": "stop"}).json()["id"])
                else:
                    status = http.get("/api/status").json()
                    assert status["estop"] is True and status["mode"] == "estop"
                    refused = http.post("/api/command", json={"cmd": "leg", "segment": "a", "angle": 5})
                    assert refused.status_code == 409 and "emergency stop" in refused.json()["reason"]
                    assert refused.json()["id"] > max(ids)
                    assert http.get("/api/command/%d" % ids[0]).status_code == 404  # not another command's
        finally:
            process.kill()  # no clean shutdown: the latch must already be on disk
            process.wait(timeout=10)
    assert json.loads(state.read_text())["estop"] is True
