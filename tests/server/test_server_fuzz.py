"""Property-based fuzz of the API over the real twin: no input, however odd, gets a 500.

Two fuzzers: hypothesis strategies of our own (any JSON, any bytes, any path), and schemathesis over the
server's own OpenAPI spec (every operation, with inputs that fit it and inputs that break it). Both are
derandomized and bounded, and send only to the test's server on 127.0.0.1."""

import json
from urllib.parse import quote

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flipwalker import protocol
from flipwalker.server.app import create_app
from live_server import AUTH, TOKEN


class _SpecOnly:
    """Enough of a twin backend to build the app whose OpenAPI spec the fuzz reads (nothing is served)."""

    twin = True


STREAMS = ("/stream", "/api/events")
SPEC = create_app(_SpecOnly(), TOKEN).openapi()
schema = schemathesis.openapi.from_dict(SPEC)
schema.config.generation.update(modes=list(schemathesis.GenerationMode), deterministic=True, max_examples=40)

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)

scalars = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20)
json_values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=12)
argument_names = st.sampled_from(sorted({a for spec in protocol.COMMANDS.values() for a in spec} | {"cmd", "x"}))
arguments = scalars | st.floats(-200, 200) | st.sampled_from(protocol.SEGMENTS + protocol.DIRECTIONS)
commands = st.builds(lambda name, extra: {**extra, "cmd": name},
                     st.sampled_from(sorted(protocol.COMMANDS) + ["", "STOP", "flip"]),
                     st.dictionaries(argument_names, arguments, max_size=4))


@pytest.fixture(scope="module")
def http(live):
    with httpx.Client(base_url=live.url, headers=AUTH, timeout=10) as client:
        yield client
        client.post("/api/command", json={"cmd": "stop"})


def check(response):
    """No 5xx; every 4xx says why in JSON."""
    assert response.status_code < 500, response.text
    if response.status_code < 400:
        return response.json() if response.content else None
    body = response.json()
    assert body.get("error") or body.get("reason"), body
    return body


@FUZZ
@given(body=commands | json_values)
def test_any_json_command_gets_a_record_or_a_4xx(http, body):
    if isinstance(body, dict) and body.get("cmd") == "estop":
        body = {**body, "cmd": "clear"}  # a latched e-stop would make the rest of the run trivial
    response = http.post("/api/command", content=json.dumps(body), headers={"Content-Type": "application/json"})
    record = check(response)
    if response.status_code in (200, 202):
        assert record["status"] in ("queued", "running", "done")
    http.post("/api/command", json={"cmd": "stop"})


@FUZZ
@given(raw=st.binary(max_size=protocol.MAX_BODY_BYTES + 64))
def test_any_bytes_as_a_body_get_no_500(http, raw):
    check(http.post("/api/command", content=raw))


@FUZZ
@given(segment=st.text(max_size=12))
def test_any_outcome_path_gets_no_500(http, segment):
    check(http.get("/api/command/" + quote(segment, safe="")))


@schema.parametrize()
@settings(max_examples=40, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
def test_the_openapi_fuzz_finds_no_5xx(case, live, http):
    """Every operation of the spec with schemathesis' cases, valid and not, under the token (schemathesis
    does not read the endless streams: the test opens those itself, takes the answer's head, closes)."""
    if case.method == "POST" and case.path == "/api/command" and isinstance(case.body, dict) \
            and case.body.get("cmd") == "estop":
        case.body = {**case.body, "cmd": "stop"}  # a latched e-stop would make the rest of the run trivial
    if case.path in STREAMS:  # endless by design: open it, read the answer's head, close it
        headers = {**{k: str(v) for k, v in (case.headers or {}).items()}, **AUTH}
        with httpx.stream(case.method, live.url + case.formatted_path, params=case.query, headers=headers,
                          timeout=10) as response:
            assert response.status_code < 500, (case.path, response.status_code)
        return
    response = case.call(base_url=live.url, headers=dict(AUTH), timeout=10)
    assert response.status_code < 500, (case.method, case.path, response.status_code, response.text[:300])
    if response.status_code >= 400 and "application/json" in " ".join(response.headers.get("content-type", [])):
        body = response.json()
        assert body.get("error") or body.get("reason"), body


def test_twin_is_healthy_after_the_fuzz(http, runner):
    status = http.get("/api/status")
    assert status.status_code == 200 and runner.alive
    assert http.get("/api/twin").json()["errors"] == 0
