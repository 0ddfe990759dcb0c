"""A stranger without the token floods the served twin with 400 connections (idle ones, and ones that
pipeline `GET /panel.js`); an e-stop over a new connection still latches within 1 s, every time."""

import httpx

from flipwalker.design.params import MODEL_S
from flipwalker.server.app import create_app
from flipwalker.server.backends import TwinBackend
from flipwalker.server.runner import TwinRunner
from flood import TRIES, WITHIN_S, estop, flood
from live_server import AUTH, TOKEN, LiveServer


def test_an_estop_over_a_new_connection_latches_under_400_connections_without_the_token():
    runner = TwinRunner.build(MODEL_S, seed=1).start()
    try:
        with LiveServer(create_app(TwinBackend(runner), TOKEN)) as server, \
                httpx.Client(base_url=server.url, headers=AUTH, timeout=10) as operator:
            assert operator.get("/api/status").status_code == 200  # the operator's connection, from before
            port = int(server.url.rsplit(":", 1)[1])
            results = []
            with flood(port, 200, 200) as attack:
                for _ in range(TRIES):
                    code, seconds = estop(port, TOKEN)
                    latched = runner.telemetry()["estop"]
                    results.append((code, latched, round(seconds, 3)))
                    _, record = runner.answer({"cmd": "clear"}, "test")
                    runner.answer({"cmd": "release", "lease": record["lease"]}, "test")
                assert operator.get("/api/status").status_code == 200  # its connection was kept
            print("e-stops under the flood (code, latched, s):", results, "flood connections:", attack.opened)
            assert all(code == 200 and latched and s < WITHIN_S for code, latched, s in results), results
            assert attack.opened > 400  # the server dropped the stranger's connections to let the e-stops in
    finally:
        runner.close()
