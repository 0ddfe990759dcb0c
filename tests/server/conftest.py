"""Fixtures: a real uvicorn server on a loopback port over the real Twin, Sequencer and Controller."""

import httpx
import pytest

from flipwalker import gate
from flipwalker.design.params import MODEL_L
from flipwalker.server.app import create_app
from flipwalker.server.backends import TwinBackend
from flipwalker.server.runner import TwinRunner
from live_server import AUTH, TOKEN, Driver, LiveServer

MANY = 10 ** 6  # wrong tokens before a lockout, for the server that the tests of every kind of bad input share


@pytest.fixture(scope="module")
def runner():
    runner = TwinRunner.build(MODEL_L, terrain="floor", seed=0).start()
    yield runner
    runner.close()


@pytest.fixture(scope="module")
def live(runner):
    """The app over the runner (the lockout after wrong tokens has its own tests, over its own server)."""
    with LiveServer(create_app(TwinBackend(runner), TOKEN, gate=gate.Gate(TOKEN, limit=MANY, limit_all=MANY))) as server:
        yield server


@pytest.fixture
def client(live, runner):
    """An authorised Driver (it holds the lease from its `clear` on) on a twin that was just stopped, cleared
    and reset; it releases the lease at the end."""
    with httpx.Client(base_url=live.url, headers=AUTH, timeout=10) as http:
        driver = Driver(http)
        assert driver.command({"cmd": "clear"}).status_code == 200, "the lease is held by an earlier test"
        assert http.post("/api/twin/reset").status_code == 200
        yield driver
        driver.close()
