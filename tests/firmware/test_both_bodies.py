"""The contracts of tests/contracts.py over both bodies: the served twin (the app `flipwalker serve` runs, over
a real TwinRunner, as tests/server does) and the firmware app (on the fake board, as test_fw_http.py serves
it), each over a real socket. It lives with the firmware tests because their conftest installs the fake
`machine` and `network` the firmware imports; the twin needs nothing of it.

Where the bodies differ, the `Body` each fixture builds says so, field by field."""

import httpx
import pytest

from contracts import CONTRACTS, Body
from flipwalker import protocol
from fw_served import served_firmware
from fw_support import TOKEN as FIRMWARE_TOKEN
from live_server import TOKEN as TWIN_TOKEN
from live_server import LiveServer

HALF_DUTY = 32768  # the motor PWM's duty_u16 at the contracts' drive of 0.5


def _twin():
    from flipwalker.design.params import MODEL_L
    from flipwalker.server.app import create_app
    from flipwalker.server.backends import TwinBackend
    from flipwalker.server.runner import TwinRunner

    runner = TwinRunner.build(MODEL_L, terrain="floor", seed=0).start()
    try:
        with LiveServer(create_app(TwinBackend(runner), TWIN_TOKEN)) as server, \
                httpx.Client(base_url=server.url, headers={"Authorization": "Bearer " + TWIN_TOKEN},
                             timeout=10) as http:

            def wheel():
                return abs(http.get("/api/status").json()["wheels"]["left"])

            def segments():
                return http.get("/api/twin").json()["segments"]

            def moved(before, after):  # metres: the segments' centres
                return any(max(abs(p - q) for p, q in zip(before[s]["pos"], after[s]["pos"])) >= 0.01
                           for s in protocol.SEGMENTS)

            def reset():
                assert http.post("/api/twin/reset").status_code == 200

            yield Body("twin", server.url, TWIN_TOKEN,
                       wheels_driven=lambda: wheel() > 1.0,  # rad/s, measured on the simulated wheel
                       wheels_at_rest=lambda: wheel() < 0.5,
                       rest_s=1.0,  # the simulated wheels spin down after the cancel cuts their duty
                       poll_s=0.01,
                       pose=segments, moved=moved,
                       flips_seen=lambda: None,  # nothing outside the controller counts the twin's flips
                       final_s=15.0, reset=reset)
    finally:
        runner.close()


def _firmware():
    with served_firmware() as robot:
        motors = [robot.pwm("motors", side) for side in ("left", "right")]

        def pose():
            flips = robot.flips
            return flips.flips, flips.turning, dict(flips.pitch)

        yield Body("firmware", robot.url, FIRMWARE_TOKEN,
                   wheels_driven=lambda: all(m.duty_u16() == HALF_DUTY for m in motors),  # at the motor's pin
                   wheels_at_rest=lambda: all(m.duty_u16() == 0 for m in motors),
                   rest_s=0.1,  # the pin is cut in the control tick (50 Hz) that cancels
                   poll_s=0.005,
                   pose=pose, moved=lambda before, after: before != after,
                   flips_seen=lambda: robot.flips.flips,  # the kinematic world's own count
                   final_s=15.0, reset=lambda: None)  # no reset route: the world's flips are counted from here


@pytest.fixture(scope="module", params=["twin", "firmware"])
def body(request):
    yield from (_twin() if request.param == "twin" else _firmware())


@pytest.mark.parametrize("contract", CONTRACTS, ids=lambda c: c.__name__)
def test_both_bodies_keep_the_contract(body, contract):
    contract(body)
