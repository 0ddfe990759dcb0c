"""The HTTP API over the real twin: access, every kind of bad input, outcomes, safety, stream, events."""

import io
import json
import time
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from live_server import AUTH, TOKEN, final_record
from polling import wait_for
from flipwalker import gate, protocol

GUARDED = [("GET", "/api/status"), ("POST", "/api/command"), ("GET", "/api/command/1"),
           ("GET", "/api/events"), ("GET", "/stream"), ("GET", "/api/twin"), ("POST", "/api/twin/reset")]


def post(client, body):
    return client.command(body)


def test_panel_and_docs_are_served_without_token(live):
    index = httpx.get(live.url + "/")
    assert index.status_code == 200 and "text/html" in index.headers["content-type"]
    for name in ("panel.js", "panel.css"):
        assert name in index.text
        assert httpx.get(live.url + "/" + name).status_code == 200
    assert httpx.get(live.url + "/docs").status_code == 200
    paths = httpx.get(live.url + "/openapi.json").json()["paths"]
    for method, path, _ in protocol.ROUTES:
        if path != "/":
            assert method.lower() in paths[path], path
    variants = paths["/api/command"]["post"]["requestBody"]["content"]["application/json"]["schema"]["oneOf"]
    assert sorted(v["title"] for v in variants) == sorted(protocol.COMMANDS)


def test_openapi_declares_the_bearer_token_on_every_guarded_route(live):
    spec = httpx.get(live.url + "/openapi.json").json()
    assert spec["components"]["securitySchemes"]["token"] == {**spec["components"]["securitySchemes"]["token"],
                                                              "type": "http", "scheme": "bearer"}
    guarded = {(m.lower(), path) for m, path, _ in protocol.ROUTES if path != "/"} | {("get", "/api/twin")}
    secured = {(m, path) for path, ops in spec["paths"].items() for m, op in ops.items()
               if op.get("security") == [{"token": []}]}
    assert guarded <= secured and all(gate.needs_token(path) for _, path in secured)


@pytest.mark.parametrize("method,path", GUARDED)
@pytest.mark.parametrize("headers,params", [({}, {}), ({"Authorization": "Bearer nope"}, {}),
                                            ({}, {"token": "nope"}), ({"Authorization": TOKEN}, {})])
def test_every_guarded_route_needs_the_right_token(live, method, path, headers, params):
    response = httpx.request(method, live.url + path, headers=headers, params=params,
                             json={"cmd": "stop"} if method == "POST" else None)
    assert response.status_code == 401
    given = gate.presented_token(headers.get("Authorization"), params.get("token"))
    assert response.json()["error"] == gate.token_refused(given)  # the firmware's words too


def test_token_in_the_query_works_for_img_and_eventsource(live):
    response = httpx.get(live.url + "/api/status", params={"token": TOKEN})
    assert response.status_code == 200
    assert set(response.json()) == set(protocol.TELEMETRY_FIELDS)


def test_unknown_command_is_rejected_with_a_reason_and_an_outcome(client):
    response = post(client, {"cmd": "dance"})
    assert response.status_code == 400
    record = response.json()
    assert record["status"] == "rejected" and "unknown command 'dance'" in record["reason"]
    assert client.get("/api/command/%d" % record["id"]).json() == record


@pytest.mark.parametrize("body,words", [
    ({"cmd": "leg", "segment": "a", "angle": 135.5}, "out of range"),
    ({"cmd": "leg", "segment": "c", "angle": 10}, "must be one of"),
    ({"cmd": "drive", "left": 1.01, "right": 0}, "out of range"),
    ({"cmd": "drive", "left": 0.5, "right": 0.5, "duration": 60}, "out of range"),
    ({"cmd": "turn", "speed": "fast"}, "must be a number"),
    ({"cmd": "flip_forward", "steps": 0}, "out of range"),
    ({"cmd": "flip_forward", "steps": 1.5}, "whole number"),
    ({"cmd": "stop", "now": True}, "takes no argument"),
    ({"cmd": "leg", "segment": "a"}, "needs argument 'angle'"),
])
def test_out_of_range_and_malformed_arguments_move_nothing(client, runner, body, words):
    before = client.get("/api/status").json()["legs"]
    response = post(client, body)
    assert response.status_code == 400
    assert words in response.json()["reason"]
    time.sleep(0.2)  # nothing to wait for: the time a wrongly taken command would take to show
    status = client.get("/api/status").json()
    assert status["current"] is None
    assert status["legs"] == pytest.approx(before, abs=1.0)


@pytest.mark.parametrize("raw", [b"{bad", b"", b"cmd=stop", b"\xff\xfe", b"[" * 1000, b'{"cmd": "stop"'])
def test_malformed_json_is_400(client, raw):
    response = client.post("/api/command", content=raw, headers={"Content-Type": "application/json"})
    assert response.status_code == 400
    assert response.json()["error"].startswith("malformed JSON")


@pytest.mark.parametrize("body", ["array", "scalar", "null"])
def test_json_that_is_not_an_object_is_rejected(client, body):
    raw = {"array": '[{"cmd": "stop"}]', "scalar": "3", "null": "null"}[body]
    response = client.post("/api/command", content=raw, headers={"Content-Type": "application/json"})
    assert response.status_code == 400 and "JSON object" in response.json()["reason"]


def test_oversized_body_is_413_with_or_without_content_length(client):
    big = json.dumps({"cmd": "stop", "pad": "x" * protocol.MAX_BODY_BYTES}).encode()
    json_type = {"Content-Type": "application/json"}
    assert client.post("/api/command", content=big, headers=json_type).status_code == 413

    def chunks():
        for _ in range(4):
            yield big[: protocol.MAX_BODY_BYTES // 2]

    response = client.post("/api/command", content=chunks(), headers=json_type)  # chunked: no length to trust
    assert response.status_code == 413 and "at most" in response.json()["error"]


def test_unknown_outcome_is_404_and_bad_id_is_422(client):
    assert client.get("/api/command/987654").status_code == 404
    response = client.get("/api/command/abc")
    assert response.status_code == 422 and "id" in response.json()["error"]


def test_stop_cancels_the_running_motion_and_the_queue(client):
    first = post(client, {"cmd": "flip_forward", "steps": 4}).json()
    second = post(client, {"cmd": "flip_backward", "steps": 4}).json()
    assert first["status"] in ("queued", "running") and second["status"] == "queued"
    assert post(client, {"cmd": "stop"}).json()["status"] == "done"
    for record in (first, second):
        outcome = client.get("/api/command/%d" % record["id"]).json()
        assert outcome["status"] == "cancelled" and "stop" in outcome["reason"]


def test_estop_latches_until_clear(client):
    running = post(client, {"cmd": "flip_forward"}).json()
    assert post(client, {"cmd": "estop"}).status_code == 200
    assert client.get("/api/command/%d" % running["id"]).json()["status"] == "cancelled"
    for body in ({"cmd": "flip_forward"}, {"cmd": "leg", "segment": "a", "angle": 30},
                 {"cmd": "drive", "left": 0.5, "right": 0.5}):
        refused = post(client, body)
        assert refused.status_code == 409 and "emergency stop" in refused.json()["reason"]
    legs = client.get("/api/status").json()["legs"]
    time.sleep(0.3)  # nothing to wait for: the legs are given the time to move, and must not
    status = client.get("/api/status").json()
    assert status["estop"] is True and status["mode"] == "estop"
    assert status["legs"] == pytest.approx(legs, abs=1.0)
    assert post(client, {"cmd": "clear"}).status_code == 200
    assert post(client, {"cmd": "leg", "segment": "a", "angle": 30}).status_code == 202


def test_leg_command_moves_that_leg(client):
    record = post(client, {"cmd": "leg", "segment": "b", "angle": 45}).json()
    assert final_record(client, record["id"], 10)["status"] == "done"
    assert client.get("/api/status").json()["legs"]["b"] == pytest.approx(45, abs=5)


def test_drive_runs_and_the_deadman_stops_it(client):
    record = post(client, {"cmd": "drive", "left": 0.8, "right": 0.8, "duration": 0.4}).json()
    assert record["status"] == "running"
    spinning = wait_for(lambda: abs(client.get("/api/status").json()["wheels"]["left"]) > 1.0, 0.4)
    assert spinning, "wheels did not spin up"
    assert final_record(client, record["id"], 2.0)["status"] == "done"
    still = wait_for(lambda: abs(client.get("/api/status").json()["wheels"]["left"]) < 0.5,
                     protocol.DEADMAN_S + 0.5)
    assert still, "wheels still turning after the deadman"


def test_flood_of_1000_commands_gets_answers_and_the_twin_stays_healthy(client, runner):
    bodies = [{"cmd": "step"}, {"cmd": "flip_forward", "steps": 2}, {"cmd": "nope"},
              {"cmd": "leg", "segment": "a", "angle": 999}, {"cmd": "drive", "left": 0.2, "right": 0.2}]
    sim_before = runner.sim_time

    lease = client.lease

    def one(i):
        response = client.post("/api/command", json={**bodies[i % len(bodies)], "lease": lease})
        return response.status_code, response.json()

    with ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(one, range(1000)))
    assert all(code in (200, 202, 400, 409) for code, _ in answers)
    assert all(body["status"] in protocol.FINAL + ("queued", "running") for _, body in answers)
    refused = [body["reason"] for code, body in answers if code == 409]
    assert any("queue full" in r for r in refused)  # the queue is bounded and says so
    assert all(body["reason"] for code, body in answers if code >= 400)
    ids = [body["id"] for _, body in answers]
    assert len(set(ids)) == 1000  # every command got its own id
    assert post(client, {"cmd": "stop"}).status_code == 200
    status = client.get("/api/status").json()
    assert status["queue"] == 0 and status["current"] is None
    time.sleep(1.0)  # the twin runs on a while after the flood: its health over that second is the test
    state = client.get("/api/twin").json()
    assert runner.alive and state["errors"] == 0
    assert runner.sim_time > sim_before
    assert state["real_time_factor"] > 0.5


def test_stream_is_mjpeg_of_320x240_frames(live):
    from PIL import Image

    frames = []
    with httpx.stream("GET", live.url + "/stream", params={"token": TOKEN}, timeout=20) as response:
        assert response.status_code == 200
        assert response.headers["content-type"] == "multipart/x-mixed-replace; boundary=frame"
        buffer = b""
        for chunk in response.iter_bytes():
            buffer += chunk
            while len(frames) < 10 and b"\r\n\r\n" in buffer:
                head, rest = buffer.split(b"\r\n\r\n", 1)
                assert head.startswith(b"--frame\r\nContent-Type: image/jpeg\r\n")
                length = int(head.split(b"Content-Length: ")[1])
                if len(rest) < length + 2:
                    break
                frames.append((time.monotonic(), rest[:length]))
                buffer = rest[length + 2:]
            if len(frames) >= 10:
                break
    assert len(frames) == 10
    assert Image.open(io.BytesIO(frames[-1][1])).size == (320, 240)
    span = frames[-1][0] - frames[1][0]  # from the second frame: the first waits for the GL context
    assert span < 8 / 5.0, "8 frames took %.2f s: under 5 fps even on a busy machine" % span


def test_events_carry_telemetry_records(live):
    with httpx.stream("GET", live.url + "/api/events", headers=AUTH, timeout=10) as response:
        assert response.headers["content-type"].startswith("text/event-stream")
        records = []
        for line in response.iter_lines():
            if line.startswith("data: "):
                records.append(json.loads(line[6:]))
                if len(records) == 2:
                    break
    assert all(set(r) == set(protocol.TELEMETRY_FIELDS) for r in records)
    assert records[1]["uptime"] > records[0]["uptime"]


def test_a_reset_half_way_through_a_cycle_leaves_the_gait_knowing_which_segment_leads(client):
    first = post(client, {"cmd": "flip_forward", "steps": 2}).json()
    assert final_record(client, first["id"], 20)["status"] == "done"
    assert client.get("/api/status").json()["config"]["lead"] == "b"  # half a cycle: b leads
    assert client.post("/api/twin/reset").status_code == 200
    assert wait_for(lambda: client.get("/api/status").json()["config"]["lead"] == "a", 2)
    cycle = post(client, {"cmd": "flip_forward", "steps": 4}).json()
    assert final_record(client, cycle["id"], 30)["status"] == "done"
