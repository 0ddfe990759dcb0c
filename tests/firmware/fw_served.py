"""The firmware serving over a real socket (CPython only): microdot's own server in a thread on the fake board
with the real clock, the 50 Hz control loop feeding the fake watchdog, and a thread that plays the kinematic
flips to the fake IMUs. Shared by test_fw_http.py and the contracts both bodies keep (test_both_bodies.py)."""

import asyncio
import contextlib
import socket
import threading
import time

import httpx

import fake_machine
import main
from fw_support import PANEL, board, settings
from kinematic import KinematicFlips
from polling import wait_for

IMUS = {"a": 0x68, "b": 0x69}


class Served:
    """What a test of the served firmware reaches: url, cfg (its settings), app, controller, flips (the
    ground truth of the kinematic world: flips done, the one turning)."""

    def __init__(self, url, cfg, app, controller, flips):
        self.url, self.cfg, self.app, self.controller, self.flips = url, cfg, app, controller, flips

    def pwm(self, part, name):
        pins = self.cfg[part][name]
        return fake_machine.pwms[pins["pin"] if part == "servos" else pins["pwm"]]


def world(body, flips, stop):
    """The ground the robot flips on, in real time: every 20 ms the legs' angles move the kinematic flips,
    and the fake MPU-6050s read them."""
    last = time.monotonic()
    while not stop.wait(0.02):
        now = time.monotonic()
        flips.step(now - last, {"a": body.leg_angle("a"), "b": body.leg_angle("b")})
        last = now
        for segment in IMUS:
            fake_machine.devices[IMUS[segment]].move(*flips.imu(segment))


def _answers(url):
    try:
        return httpx.get(url + "/", timeout=1).status_code == 200
    except httpx.TransportError:
        return False


@contextlib.contextmanager
def served_firmware(read_timeout_s=None, max_connections=None):
    """The firmware serving on 127.0.0.1:<free port> until the block ends; yields a Served. read_timeout_s,
    max_connections: the app's limits, where a test wants other than the shipped ones."""
    board(real_time=True)
    cfg = settings()
    app, controller = main.build(cfg, PANEL)
    if read_timeout_s is not None:
        app.read_timeout_s = read_timeout_s
    if max_connections is not None:
        app.max_connections = max_connections
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    loop = asyncio.new_event_loop()
    flips, stop = KinematicFlips(), threading.Event()

    async def serve():
        loop_task = asyncio.create_task(main.control_loop(controller, cfg["gait_hz"], main.watchdog()))
        await app.start_server(host="127.0.0.1", port=port)
        loop_task.cancel()

    thread = threading.Thread(target=loop.run_until_complete, args=(serve(),), daemon=True)
    thread.start()
    threading.Thread(target=world, args=(controller.body, flips, stop), daemon=True).start()
    url = "http://127.0.0.1:%d" % port
    try:
        assert wait_for(lambda: _answers(url), 10), "the firmware did not start serving"
        yield Served(url, cfg, app, controller, flips)
    finally:
        stop.set()
        loop.call_soon_threadsafe(app.shutdown)
        thread.join(5)
