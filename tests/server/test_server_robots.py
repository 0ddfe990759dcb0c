"""`serve --robots N`: two robots in one twin world, each with its own API and panel under its own prefix."""

import time

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, settings

from flipwalker.design.params import MODEL_L
from flipwalker.server.app import create_app
from flipwalker.server.backends import TwinBackend
from flipwalker.server.robots import Robots
from flipwalker.server.runner import TwinRunner
from live_server import AUTH, TOKEN, LiveServer
from polling import wait_for


@pytest.fixture(scope="module")
def two():
    runners = TwinRunner.build_world(MODEL_L, 2)
    app = Robots([TwinBackend(r.start()) for r in runners], TOKEN)
    with LiveServer(app) as server, httpx.Client(base_url=server.url, headers=AUTH, timeout=10) as http:
        yield http


def _legs(http, prefix):
    return http.get(prefix + "/api/status").json()["legs"]


def _settled(http, prefix, segment, angle, timeout=5.0):
    assert wait_for(lambda: abs(_legs(http, prefix)[segment] - angle) <= 1.0, timeout), _legs(http, prefix)


def _flat(http, prefix):
    return http.get(prefix + "/api/twin").json()["segments"]["a"]["pos"][2] < 0.03


def test_each_robot_answers_under_its_own_prefix_and_the_bare_paths_are_robot_1s(two):
    assert two.get("/r1/api/robots").json() == {"robots": ["r1", "r2"], "this": "r1"}
    assert two.get("/r2/api/robots").json() == {"robots": ["r1", "r2"], "this": "r2"}
    assert two.get("/api/robots").json()["this"] == "r1"
    assert two.post("/r2/api/command", json={"cmd": "leg", "segment": "a", "angle": 60}).status_code == 202
    _settled(two, "/r2", "a", 60.0)
    assert _legs(two, "/r1")["a"] == 0.0 and _legs(two, "")["a"] == 0.0  # robot 1 did not move
    one, other = two.get("/r1/api/twin").json(), two.get("/r2/api/twin").json()
    assert other["segments"]["a"]["pos"][2] > one["segments"]["a"]["pos"][2] + 0.03  # robot 2 stands on its legs
    assert abs(other["segments"]["a"]["pos"][1] - one["segments"]["a"]["pos"][1] - 0.4) < 0.01  # side by side
    assert abs(other["sim_time"] - one["sim_time"]) < 0.5  # one world, one clock


def test_a_reset_is_the_worlds_and_folds_every_robot(two):
    assert two.post("/r1/api/command", json={"cmd": "leg", "segment": "a", "angle": 60}).status_code == 202
    _settled(two, "/r1", "a", 60.0)
    assert two.post("/r2/api/twin/reset").status_code == 200
    assert _legs(two, "/r1") == {"a": 0.0, "b": 0.0} and _legs(two, "/r2") == {"a": 0.0, "b": 0.0}
    assert wait_for(lambda: all(_flat(two, p) for p in ("/r1", "/r2")), 5)  # both fold down flat


def test_the_token_guards_every_robot_and_a_bare_prefix_is_redirected(two):
    bare = httpx.Client(base_url=str(two.base_url), timeout=10)
    assert bare.get("/r2/api/status").status_code == 401
    assert bare.get("/r2/api/status", headers={"Authorization": "Bearer wrong"}).status_code == 401
    moved = bare.get("/r2")
    assert moved.status_code == 308 and moved.headers["location"] == "/r2/"
    panel = bare.get("/r2/")
    assert panel.status_code == 200 and 'id="robots"' in panel.text  # the panel, with its robot selector
    assert bare.get("/r3/api/status").status_code == 404  # no third robot: robot 1's app has no such route


def test_a_trailing_slash_or_an_odd_path_under_a_prefix_never_reaches_another_robot(two):
    before = two.get("/r1/api/status").json()
    assert two.post("/r2/api/command/", json={"cmd": "estop"}, follow_redirects=True).status_code == 404
    assert two.post("/r2/api/command/", json={"cmd": "leg", "segment": "a", "angle": 60},
                    follow_redirects=True).status_code == 404
    time.sleep(0.3)  # nothing to wait for: robot 1 is given the time to do what it must not
    after = two.get("/r1/api/status").json()
    assert not after["estop"] and after["legs"] == before["legs"]  # robot 1 neither latched nor moved
    bare = httpx.Client(base_url=str(two.base_url), timeout=10)
    for path in ("/r2%0a", "/r2%0a/api/status", "/r2%0d%0aX:%20y", "/r1%00", "/r9/", "/r2//api/status",
                 "/r1/api/command/%C4%80"):  # a character past latin-1 once broke the prefix's dispatch
        answer = bare.get(path)
        assert answer.status_code in (400, 401, 404) and "\n" not in answer.headers.get("location", ""), path


def test_serve_robots_2_prints_both_prefixes_and_refuses_a_recording():
    from flipwalker.server import launch

    process, url = launch.serve("--robots", "2", "--token", TOKEN)
    try:
        assert httpx.get(url + "r2/api/status", headers=AUTH, timeout=10).status_code == 200
    finally:
        process.terminate()
        process.wait(10)
    with pytest.raises(launch.LaunchError, match="--robots"):
        launch.serve("--robots", "2", "--log", "logs")


class _Twin:
    """Enough of a twin backend to build the app whose OpenAPI spec the fuzz reads (nothing is served)."""

    twin = True


def _under(spec, prefixes):
    """The one-robot spec with every path under each prefix (operation ids made unique per prefix)."""
    paths = {}
    for prefix in prefixes:
        for path, operations in spec["paths"].items():
            paths[prefix + path] = {method: {**op, "operationId": prefix[1:] + "_" + op.get("operationId", method)}
                                    for method, op in operations.items()}
    return {**spec, "paths": paths}


ROBOTS_SPEC = _under(create_app(_Twin(), TOKEN).openapi(), ("", "/r1", "/r2"))
robots_schema = schemathesis.openapi.from_dict(ROBOTS_SPEC)
robots_schema.config.generation.update(modes=list(schemathesis.GenerationMode), deterministic=True, max_examples=15)


@robots_schema.parametrize()
@settings(max_examples=15, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
def test_the_openapi_fuzz_over_two_robots_finds_no_5xx(case, two):
    """Every operation under the bare paths, /r1 and /r2, valid inputs and not: never a 5xx, every 4xx says why."""
    if case.method == "POST" and case.path.endswith("/api/command") and isinstance(case.body, dict) \
            and case.body.get("cmd") == "estop":
        case.body = {**case.body, "cmd": "stop"}  # a latched e-stop would make the rest of the run trivial
    if case.path.endswith(("/stream", "/api/events")):  # endless by design: read the answer's head, close
        with httpx.stream(case.method, str(two.base_url) + case.formatted_path, params=case.query, headers=AUTH,
                          timeout=10) as response:
            assert response.status_code < 500, (case.path, response.status_code)
        return
    response = case.call(base_url=str(two.base_url), headers=dict(AUTH), timeout=10)
    assert response.status_code < 500, (case.method, case.path, response.status_code, response.text[:300])
    if response.status_code >= 400 and "application/json" in response.headers.get("content-type", ""):
        body = response.json()
        assert body.get("error") or body.get("reason") or body.get("detail"), body
