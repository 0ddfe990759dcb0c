"""The firmware's HTTP API through microdot's TestClient, over main.build() on the fake board.

Same routes, codes and error bodies as `flipwalker serve`. Runs on CPython and inside MicroPython.
"""

import json
import math
import os

import fake_machine
import main
from flipwalker import gate, protocol
from fw_support import AUTH, HOST, PANEL, REAL_CLOCK, TOKEN, board, close, raises, scratch, settings
from kinematic import KinematicFlips
from microdot.test_client import TestClient

IMUS = {"a": 0x68, "b": 0x69}
JSON = {"Content-Type": "application/json"}


class Robot:
    """The built firmware over a fresh fake board: the test client, the controller and the chips.
    The fake MPU-6050s report the flips that kinematic.py makes of the legs' motion. Like the panel, the
    client keeps the lease its first motion took, sends every command under it, and shows a sign of life
    every 0.2 s while run() ticks (alive=False: it has gone, without a goodbye)."""

    def __init__(self, volts=3.9, weak=False, state=None, **changes):
        self.clock, self.ina = board(volts)
        self.flips = KinematicFlips(weak)
        self.cfg = settings(**changes)
        app, self.controller = main.build(self.cfg, PANEL, state)
        self.client = TestClient(app, host=HOST)
        self.lease = None
        self.alive = True

    def pwm(self, part, name):
        pins = self.cfg[part][name]
        return fake_machine.pwms[pins["pin"] if part == "servos" else pins["pwm"]]

    def run(self, seconds):
        """What the control loop does on the robot: tick at 50 Hz while the clock runs."""
        body = self.controller.body
        for k in range(int(round(seconds * 50))):
            self.clock.advance(0.02)
            self.flips.step(0.02, {"a": body.leg_angle("a"), "b": body.leg_angle("b")})
            for segment in IMUS:
                fake_machine.devices[IMUS[segment]].move(*self.flips.imu(segment))
            if self.alive and self.lease is not None and k % 10 == 9:
                self.controller.answer({"cmd": "keepalive", "lease": self.lease})
            self.controller.tick()

    async def command(self, obj, headers=AUTH):
        if self.lease is not None and isinstance(obj, dict) and "lease" not in obj:
            obj = dict(obj)
            obj["lease"] = self.lease
        res = await self.client.post("/api/command", headers=dict(headers), body=obj)
        if isinstance(res.json, dict) and "lease" in res.json:
            self.lease = res.json["lease"]
        return res

    def pulses_within_limits(self):
        """Every pulse ever sent lies in the +-135 degree mapping, 500..2500 us (within one duty step)."""
        for segment in ("a", "b"):
            pwm = self.pwm("servos", segment)
            step = pwm.high_us(1)
            for duty in pwm.history:
                if duty and not 500 - step <= pwm.high_us(duty) <= 2500 + step:
                    return False
        return True


async def test_every_api_route_needs_the_token():
    robot = Robot()
    for path in ("/api/status", "/api/command/1", "/api/events", "/stream"):
        for headers in ({}, {"Authorization": "Bearer wrong-token-000"}, {"Authorization": TOKEN}):
            res = await robot.client.get(path, headers=headers)
            assert res.status_code == 401, (path, headers, res.status_code)
            given = gate.presented_token(headers.get("Authorization"), None)
            assert res.json["error"] == gate.token_refused(given)  # the server's words too
    res = await robot.command({"cmd": "drive", "left": 1, "right": 1}, headers={})
    assert res.status_code == 401 and robot.controller.outcome(1) is None
    assert robot.pwm("motors", "left").duty_u16() == 0
    assert (await robot.client.get("/api/status?token=" + TOKEN)).status_code == 200
    assert (await robot.client.get("/api/status", headers=AUTH)).status_code == 200


async def test_malformed_unknown_and_oversized_commands_get_a_4xx_with_a_message():
    robot = Robot()
    for body in ("{", "{'cmd': 'stop'}", b"\xff\xfe{}", "", "[1, 2", "[" * 1000):  # deeper than CPython recurses
        res = await robot.command(body, headers=dict(AUTH, **JSON))
        assert res.status_code == 400 and "malformed JSON" in res.json["error"], (body, res.status_code)
    res = await robot.command({"cmd": "moonwalk"})
    assert res.status_code == 400 and "unknown command" in res.json["reason"]
    assert res.json["status"] == protocol.REJECTED
    big = json.dumps({"cmd": "stop", "pad": "x" * protocol.MAX_BODY_BYTES})
    res = await robot.command(big)
    assert res.status_code == 413 and str(protocol.MAX_BODY_BYTES) in res.json["error"]
    res = await robot.client.get("/api/command/99999", headers=AUTH)
    assert res.status_code == 404 and "no command" in res.json["error"]
    res = await robot.client.get("/api/nothing", headers=AUTH)
    assert res.status_code == 404 and res.json["error"]


async def test_out_of_range_targets_are_refused_and_no_pulse_leaves_the_135_degree_mapping():
    robot = Robot()
    folded = [0, 4915]  # limp, then folded at boot: 1500 us
    assert robot.pwm("servos", "a").history == folded and robot.pwm("servos", "b").history == folded
    for obj in ({"cmd": "leg", "segment": "a", "angle": 135.01}, {"cmd": "leg", "segment": "b", "angle": -720},
                {"cmd": "leg", "segment": "a", "angle": "90"}, {"cmd": "drive", "left": 1.2, "right": 0},
                {"cmd": "turn", "speed": -1.5}, {"cmd": "drive", "left": 0, "right": 0, "duration": 60}):
        res = await robot.command(obj)
        assert res.status_code == 400 and res.json["reason"], obj
    robot.run(0.5)
    assert robot.pwm("servos", "a").history == folded and robot.pwm("servos", "b").history == folded
    assert robot.pwm("motors", "left").duty_u16() == 0 and robot.pwm("motors", "right").duty_u16() == 0
    res = await robot.command({"cmd": "leg", "segment": "a", "angle": 135})
    assert res.status_code == 202, res.json
    robot.run(1.0)
    outcome = (await robot.client.get("/api/command/%d" % res.json["id"], headers=AUTH)).json
    assert outcome["status"] == protocol.DONE, outcome
    assert close(robot.pwm("servos", "a").high_us(), 2500, 0.4)
    assert robot.pulses_within_limits()


async def wait_final(robot, command_id, limit_s=30):
    for _ in range(int(limit_s * 2)):
        robot.run(0.5)
        outcome = (await robot.client.get("/api/command/%d" % command_id, headers=AUTH)).json
        if outcome["status"] in protocol.FINAL:
            return outcome
    raise AssertionError("command %d still %s after %s s" % (command_id, outcome["status"], limit_s))


async def test_a_flip_walk_cycle_over_http_drives_the_servos_within_their_limits():
    robot = Robot()
    res = await robot.command({"cmd": "flip_forward"})
    assert res.status_code == 202 and res.json["status"] == protocol.RUNNING
    outcome = await wait_final(robot, res.json["id"])
    assert outcome["status"] == protocol.DONE, outcome
    assert robot.flips.flips == 4
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["config"]["pose"] == "flat" and status["config"]["lead"] == "a", status["config"]
    assert robot.pulses_within_limits()


async def test_gait_settings_reach_the_sequencer():
    robot = Robot(gait={"push_angle": math.radians(120)})
    res = await robot.command({"cmd": "step"})
    await wait_final(robot, res.json["id"])
    peak = max(robot.pwm("servos", "b").history)  # b, the trailing segment, pushes off the ground
    assert close(robot.pwm("servos", "b").high_us(peak), 1500 + 2000 * 120 / 270, 0.4)


async def test_a_flip_the_imus_never_see_fails_with_a_reason():
    robot = Robot(weak=True)  # e.g. the robot held in the hand on the bench
    res = await robot.command({"cmd": "step"})
    outcome = await wait_final(robot, res.json["id"])
    assert outcome["status"] == protocol.FAILED and outcome["reason"], outcome
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["mode"] == "error" and outcome["reason"] in status["last_error"]
    assert robot.pulses_within_limits()


async def test_estop_latches_until_clear():
    robot = Robot()
    assert (await robot.command({"cmd": "drive", "left": 0.8, "right": 0.8, "duration": 2})).status_code == 202
    robot.run(0.1)
    assert robot.pwm("motors", "left").duty_u16() > 0
    assert (await robot.command({"cmd": "estop"})).status_code == 200
    assert robot.pwm("motors", "left").duty_u16() == 0 and robot.pwm("motors", "right").duty_u16() == 0
    res = await robot.command({"cmd": "drive", "left": 0.8, "right": 0.8})
    assert res.status_code == 409 and "emergency stop" in res.json["reason"]
    robot.run(0.3)
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["estop"] is True and status["mode"] == "estop"
    assert (await robot.command({"cmd": "clear"})).status_code == 200
    assert (await robot.command({"cmd": "drive", "left": 0.8, "right": 0.8})).status_code == 202


async def test_deadman_stops_the_wheels_when_the_refresh_stops():
    robot = Robot()
    for _ in range(3):
        assert (await robot.command({"cmd": "drive", "left": 0.5, "right": -0.5, "duration": 0.5})).status_code == 202
        robot.run(0.3)
        assert robot.pwm("motors", "left").duty_u16() == 32768
    robot.run(0.24)
    assert robot.pwm("motors", "left").duty_u16() == 0 and robot.pwm("motors", "right").duty_u16() == 0


async def test_low_battery_from_the_ina226_refuses_motion():
    robot = Robot()
    robot.ina.measure(protocol.LOW_BATTERY_V - 0.2, 0.3)
    robot.run(0.1)
    res = await robot.command({"cmd": "step"})
    assert res.status_code == 409 and "low battery" in res.json["reason"]
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert close(status["battery"]["v"], protocol.LOW_BATTERY_V - 0.2, 0.002)


async def test_status_is_the_protocol_telemetry_record():
    robot = Robot()
    robot.run(0.1)
    res = await robot.client.get("/api/status", headers=AUTH)
    assert res.status_code == 200 and sorted(res.json) == sorted(protocol.TELEMETRY_FIELDS)
    assert close(res.json["battery"]["v"], 3.9, 0.002) and close(res.json["battery"]["i"], 0.35, 0.001)
    assert close(res.json["imu"]["a"]["acc"][2], 9.81, 0.01)
    assert res.json["legs"] == {"a": 0.0, "b": 0.0}


async def test_events_stream_telemetry():
    robot = Robot()
    res = await robot.client.get("/api/events?limit=2", headers=AUTH)
    assert res.status_code == 200 and res.headers["Content-Type"] == "text/event-stream"
    assert len(res.events) == 2 and sorted(res.events[0]["data_json"]) == sorted(protocol.TELEMETRY_FIELDS)


async def test_stream_redirects_to_the_camera_url_or_says_there_is_none():
    robot = Robot(camera_url="http://192.168.4.2:81/stream")
    res = await robot.client.get("/stream", headers=AUTH)
    assert res.status_code == 302 and res.headers["Location"] == "http://192.168.4.2:81/stream"
    robot = Robot()
    res = await robot.client.get("/stream?token=" + TOKEN)
    assert res.status_code == 404 and "camera" in res.json["error"]


async def test_the_chase_camera_is_twin_only_and_the_panel_can_tell_it_is_on_a_robot():
    robot = Robot(camera_url="http://192.168.4.2:81/stream")
    res = await robot.client.get("/stream?camera=chase", headers=AUTH)
    assert res.status_code == 404 and "twin only" in res.json["error"]  # not the onboard stream passed off as it
    assert (await robot.client.get("/stream?camera=onboard", headers=AUTH)).status_code == 302
    assert (await robot.client.get("/api/twin", headers=AUTH)).status_code == 404  # what panel.js asks


async def test_the_panel_is_served_without_a_token_and_nothing_outside_it():
    robot = Robot()
    res = await robot.client.get("/")
    assert res.status_code == 200 and res.headers["Content-Type"].startswith("text/html")
    assert "<" in res.text
    for name in os.listdir(PANEL):
        assert (await robot.client.get("/" + name)).status_code == 200, name
    for path in ("/../main.py", "/config.py", "/panel/../main.py", "/%2e%2e/main.py"):
        assert (await robot.client.get(path)).status_code == 404, path


async def test_a_flood_of_commands_gets_4xx_answers_and_leaves_the_robot_healthy():
    robot = Robot()
    codes = {}
    for k in range(300):
        obj = ({"cmd": "leg", "segment": "a", "angle": (k * 7) % 270 - 135}, {"cmd": "step"},
               {"cmd": "drive", "left": 0.1, "right": 0.1}, {"cmd": "bogus"}, "x")[k % 5]
        res = await robot.command(obj, headers=dict(AUTH, **JSON))
        codes[res.status_code] = codes.get(res.status_code, 0) + 1
        if k % 50 == 0:
            robot.run(0.02)
    assert sorted(codes) == [202, 400, 409], codes
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["queue"] <= protocol.QUEUE_MAX
    assert (await robot.command({"cmd": "stop"})).status_code == 200
    assert robot.pulses_within_limits()
    assert status["mode"] in ("flipping", "driving", "idle"), status


def test_wifi_joins_the_configured_network_or_opens_an_access_point():
    import fake_network

    fake, _ = board()
    fake_network.reachable.clear()
    fake_network.reachable["lab"] = "lab-password"
    wifi = {"mode": "sta", "ssid": "lab", "password": "lab-password", "timeout_s": 5, "ap_password": "fallback-pass"}
    assert main.connect(wifi)[0] == "10.0.0.42"
    start = fake.ms
    wifi["password"] = "wrong-password"
    address, keeper = main.connect(wifi)
    assert address == "192.168.4.1"  # gave up after timeout_s, opened the fallback AP: WPA2, never open
    assert fake.ms - start >= 5000
    ap = fake_network.interfaces[fake_network.AP_IF]
    assert ap.settings == {"essid": "flipwalker", "password": "fallback-pass",
                           "authmode": fake_network.AUTH_WPA2_PSK}
    assert fake_network.interfaces[fake_network.STA_IF].active() is True and keeper is not None  # still trying
    main.connect({"mode": "ap", "ssid": "walker", "password": "walker-pass", "timeout_s": 5,
                  "ap_password": "walker-pass"})
    ap = fake_network.interfaces[fake_network.AP_IF]
    assert ap.settings == {"essid": "walker", "password": "walker-pass", "authmode": fake_network.AUTH_WPA2_PSK}


async def test_control_loop_ticks_the_controller_at_the_gait_rate():
    import asyncio

    robot = Robot()
    calls = []
    robot.controller.tick = lambda: calls.append(robot.clock.ms)
    ticks_ms, ticks_diff = REAL_CLOCK[0], REAL_CLOCK[1]
    start = ticks_ms()
    task = asyncio.create_task(main.control_loop(robot.controller, 50))
    await asyncio.sleep(0.2)
    task.cancel()
    elapsed = ticks_diff(ticks_ms(), start) / 1000
    assert 3 <= len(calls) <= elapsed * 50 + 2, (len(calls), elapsed)  # 50 Hz: may fall behind, never ahead


async def test_a_fault_in_the_control_loop_latches_the_estop_and_the_loop_goes_on():
    import asyncio

    robot = Robot()
    assert (await robot.command({"cmd": "drive", "left": 0.7, "right": 0.7, "duration": 2})).status_code == 202
    robot.run(0.1)
    assert robot.pwm("motors", "left").duty_u16() > 0
    calls = []

    def faulty():
        calls.append(1)
        raise RuntimeError("i2c glitch")

    robot.controller.tick = faulty
    task = asyncio.create_task(main.control_loop(robot.controller, 50))
    await asyncio.sleep(0.1)
    task.cancel()
    assert len(calls) >= 2  # still ticking after the first fault
    assert robot.pwm("motors", "left").duty_u16() == 0 and robot.pwm("motors", "right").duty_u16() == 0
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["estop"] is True and "i2c glitch" in status["last_error"]
    assert "wheels 0, servos holding" in status["last_error"]


class CameraModule:
    """A board build's `camera` module, cnadler86's micropython-camera-API shape (camera.Camera().capture())."""

    class Camera:
        def capture(self):
            return b"\xff\xd8fake-jpeg\xff\xd9"


async def test_camera_frames_are_mjpeg_parts():
    import sys

    import app
    from drivers.camera import open_camera

    sys.modules["camera"] = CameraModule
    try:
        capture = open_camera()
    finally:
        del sys.modules["camera"]
    part = await app._Frames(capture).__anext__()
    head, jpeg = part.split(b"\r\n\r\n", 1)
    assert head.startswith(b"--frame\r\nContent-Type: image/jpeg") and b"Content-Length: 13" in head
    assert jpeg == b"\xff\xd8fake-jpeg\xff\xd9\r\n"
    assert open_camera() is None  # this build has no camera module


# -- one driver at a time, and only while it is there ------------------------------------------------------


async def test_a_second_client_cannot_drive_or_clear_while_the_lease_is_held():
    robot = Robot()
    res = await robot.command({"cmd": "drive", "left": 0.5, "right": 0.5, "duration": 2})
    assert res.status_code == 202 and robot.lease
    for obj in ({"cmd": "drive", "left": -1, "right": -1}, {"cmd": "clear"},
                {"cmd": "step", "lease": "a-guess-at-the-lease"}):
        other = await robot.client.post("/api/command", headers=dict(AUTH), body=obj)
        assert other.status_code == 409 and "lease held by 127.0.0.1" in other.json["reason"], other.json
    assert robot.pwm("motors", "left").duty_u16() == 32768
    estop = await robot.client.post("/api/command", headers=dict(AUTH), body={"cmd": "estop"})
    assert estop.status_code == 200 and robot.pwm("motors", "left").duty_u16() == 0
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["lease"]["tag"] == robot.lease[:4] and status["estop"] is True
    assert (await robot.command({"cmd": "clear"})).status_code == 200
    assert (await robot.command({"cmd": "release", "lease": robot.lease})).status_code == 200
    free = await robot.client.post("/api/command", headers=dict(AUTH), body={"cmd": "leg", "segment": "a", "angle": 9})
    assert free.status_code == 202 and free.json["lease"] != robot.lease


async def test_a_gone_clients_drive_stops_at_the_deadman_and_its_flips_at_the_end_of_the_flip():
    robot = Robot()
    res = await robot.command({"cmd": "drive", "left": 0.5, "right": 0.5, "duration": protocol.MAX_DRIVE_S})
    robot.run(1.0)
    assert robot.pwm("motors", "left").duty_u16() == 32768  # its signs of life keep it going
    robot.alive = False  # killed: no goodbye, no more keepalives
    for _ in range(40):
        robot.run(0.02)
        if robot.pwm("motors", "left").duty_u16() == 0:
            break
    gone = (await robot.client.get("/api/status", headers=AUTH)).json["lease"]["idle_s"]  # since its sign of life
    assert robot.pwm("motors", "left").duty_u16() == 0 and gone <= protocol.DEADMAN_S + 0.021, gone
    outcome = (await robot.client.get("/api/command/%d" % res.json["id"], headers=AUTH)).json
    assert outcome["status"] == protocol.CANCELLED and outcome["reason"].startswith("deadman")
    robot.alive = True
    res = await robot.command({"cmd": "flip_forward", "steps": 100})
    robot.run(0.3)
    robot.alive = False
    outcome = await wait_final(robot, res.json["id"])
    assert outcome["status"] == protocol.CANCELLED and "stopped after flip 1/100" in outcome["reason"], outcome
    assert robot.flips.flips == 1 and robot.flips.turning is None and robot.pulses_within_limits()


async def test_the_estop_and_the_ids_survive_a_reboot():
    path = scratch("flipwalker-fw-state.json")
    try:
        os.remove(path)
    except OSError:
        pass
    robot = Robot(state=path)
    first = (await robot.command({"cmd": "estop"})).json
    rebooted = Robot(state=path)
    status = (await rebooted.client.get("/api/status", headers=AUTH)).json
    assert status["estop"] is True
    res = await rebooted.command({"cmd": "drive", "left": 0.5, "right": 0.5})
    assert res.status_code == 409 and "emergency stop" in res.json["reason"] and res.json["id"] > first["id"]


async def test_battery_stop_has_hysteresis():
    robot = Robot()
    robot.ina.measure(protocol.LOW_BATTERY_V - 0.05, 0.3)
    robot.run(0.1)
    assert (await robot.command({"cmd": "step"})).status_code == 409
    robot.ina.measure(protocol.LOW_BATTERY_V + 0.1, 0.3)  # the cell recovers with the load off: not enough
    robot.run(0.1)
    assert "low battery" in (await robot.command({"cmd": "step"})).json["reason"]
    robot.ina.measure(protocol.BATTERY_RESUME_V + 0.01, 0.3)
    robot.run(0.1)
    assert (await robot.command({"cmd": "step"})).status_code == 202


# -- the API refuses bad requests with 4xx -------------------------------------------------------------------


async def test_commands_that_are_not_json_or_are_malformed_json_get_their_4xx():
    robot = Robot()
    for headers in ({}, {"Content-Type": "text/plain"}, {"Content-Type": "application/x-www-form-urlencoded"}):
        res = await robot.client.post("/api/command", headers=dict(AUTH, **headers), body='{"cmd": "estop"}')
        assert res.status_code == 415 and "application/json" in res.json["error"], headers
    assert (await robot.client.get("/api/status", headers=AUTH)).json["estop"] is False
    for raw, words in (('{"cmd": "stop", "cmd": "estop"}', "appears twice"),
                       ('{"cmd": "drive", "left": 1, "right": 1, "\\u006ceft": 0}', "appears twice"),
                       (b'{"cmd": "stop"}\xc3', "not UTF-8")):
        res = await robot.client.post("/api/command", headers=dict(AUTH, **JSON), body=raw)
        assert res.status_code == 400 and words in res.json["error"], (raw, res.json)
    res = await robot.client.post("/api/command", headers=dict(AUTH, **JSON),
                                  body='{"cmd": "drive", "left": %s, "right": 0}' % ("9" * 400))
    assert res.status_code == 400 and "finite number" in res.json["reason"]
    assert robot.controller.outcome(res.json["id"])["status"] == protocol.REJECTED


async def test_host_and_origin_must_be_ours():
    robot = Robot()
    for host in ("example.com:1234", "flipwalker.attacker.example"):
        res = await robot.client.get("/api/status", headers=dict(AUTH, Host=host))
        assert res.status_code == 403 and "not served here" in res.json["error"], host
    res = await robot.client.get("/", headers={"Host": "example.com"})
    assert res.status_code == 403
    named = Robot(hosts=["flipwalker.local"])
    assert (await named.client.get("/api/status", headers=dict(AUTH, Host="flipwalker.local"))).status_code == 200
    res = await robot.client.post("/api/command", headers=dict(AUTH, Origin="http://evil.example", **JSON),
                                  body={"cmd": "estop"})
    assert res.status_code == 403 and robot.controller.telemetry()["estop"] is False
    res = await robot.client.post("/api/command", headers=dict(AUTH, Origin="http://" + HOST, **JSON),
                                  body={"cmd": "stop"})
    assert res.status_code == 200


async def test_repeated_wrong_tokens_get_429_even_with_the_right_token():
    robot = Robot()
    for k in range(protocol.WRONG_TOKENS):
        res = await robot.client.get("/api/status", headers={"Authorization": "Bearer guess-%d" % k})
        assert res.status_code == 401
    res = await robot.client.get("/api/status", headers=AUTH)
    assert res.status_code == 429 and "too many wrong tokens" in res.json["error"]
    robot.clock.advance(protocol.LOCKOUT_S + 1)
    assert (await robot.client.get("/api/status", headers=AUTH)).status_code == 200


def test_token_comparison_takes_the_same_steps_wherever_the_strings_differ():
    class Counting:
        """A token whose bytes count how often they are looked at."""

        def __init__(self, text, seen):
            self.data, self.seen = text.encode(), seen

        def encode(self):
            return self

        def __len__(self):
            return len(self.data)

        def __getitem__(self, i):
            self.seen.append(i)
            return self.data[i]

    for given in ("x", "wrong-token-0000", TOKEN[:-1] + "!", TOKEN, TOKEN + "-and-more"):
        seen = []
        expected = Counting(TOKEN, seen)
        assert gate.same(given, expected) == (given == TOKEN)
        assert seen == list(range(len(TOKEN))), given  # every byte looked at: no early return


# -- a firmware that fails safe ----------------------------------------------------------------------------


async def test_the_watchdog_is_fed_by_the_control_loop_and_nothing_else():
    import asyncio

    robot = Robot()
    wdt = main.watchdog()
    for _ in range(20):
        await robot.command({"cmd": "leg", "segment": "a", "angle": 10})
        await robot.client.get("/api/status", headers=AUTH)
        robot.controller.tick()
    robot.clock.advance(main.WDT_MS / 1000 + 0.1)
    assert wdt.feeds == 0 and wdt.expired()  # HTTP and ticks alone: the board would reset
    raises(OSError, main.watchdog)  # one watchdog per board
    task = asyncio.create_task(main.control_loop(robot.controller, 50, wdt))
    await asyncio.sleep(0.1)
    task.cancel()
    assert wdt.feeds >= 3


async def test_a_loop_exception_leaves_wheels_at_0_servos_holding_and_says_so():
    import asyncio

    robot = Robot()
    await robot.command({"cmd": "leg", "segment": "b", "angle": 60})
    robot.run(0.5)
    held = robot.pwm("servos", "b").duty_u16()
    await robot.command({"cmd": "drive", "left": 0.7, "right": 0.7, "duration": 2})
    robot.run(0.05)
    assert robot.pwm("motors", "left").duty_u16() > 0

    def broken():
        raise MemoryError("no heap left")

    robot.controller.tick = broken
    task = asyncio.create_task(main.control_loop(robot.controller, 50))
    await asyncio.sleep(0.05)
    task.cancel()
    assert robot.pwm("motors", "left").duty_u16() == 0 and robot.pwm("motors", "right").duty_u16() == 0
    assert robot.pwm("servos", "b").duty_u16() > 0 and abs(robot.pwm("servos", "b").duty_u16() - held) < 400
    status = (await robot.client.get("/api/status", headers=AUTH)).json
    assert status["estop"] and "servos holding" in status["last_error"]


def test_every_way_out_of_main_leaves_wheels_at_0():
    robot = Robot()
    robot.controller.answer({"cmd": "drive", "left": 0.7, "right": 0.7, "duration": 2})
    assert robot.pwm("motors", "left").duty_u16() > 0

    def crashing(wifi):
        raise RuntimeError("the radio died")

    connect, main.connect = main.connect, crashing
    try:
        error = raises(RuntimeError, main.run, robot.client.app, robot.controller, robot.cfg)
        assert "radio" in str(error)
    finally:
        main.connect = connect
    assert robot.pwm("motors", "left").duty_u16() == 0 and robot.pwm("motors", "right").duty_u16() == 0


async def test_a_bad_config_boots_into_recovery_with_wheels_at_0_and_says_what_is_wrong():
    path = scratch("flipwalker-recovery-config.json")
    wifi = '"wifi": {"mode": "ap", "ssid": "robot", "password": "robot-pass", "ap_password": "robot-pass"}'
    for text, words in (('{"token": "abcdefgh-123", "gait_hz": 0, %s}' % wifi, "gait_hz"),
                        ("{corrupt", "not JSON")):
        board()
        motor = fake_machine.PWM(fake_machine.Pin(25, fake_machine.Pin.OUT), freq=1000, duty_u16=40000)
        with open(path, "w") as f:
            f.write(text)
        mode, app, reason, network = main.boot(path, PANEL, None)
        assert mode == "recovery" and words in reason
        assert (network is None) == (words == "not JSON")  # reachable on its own network where it has one
        assert fake_machine.pwms[25].duty_u16() == 0 and fake_machine.pwms[27].duty_u16() == 0
        assert motor.duty_u16() == 0 or fake_machine.pwms[25] is not motor
        client = TestClient(app, host=HOST)
        for method, route in (("GET", "/api/status"), ("POST", "/api/command"), ("GET", "/api/events")):
            res = await client.request(method, route, headers=dict(AUTH), body={"cmd": "drive"})
            assert res.status_code == 503 and words in res.json["error"] and "recovery" in res.json["error"]
        page = await client.get("/")
        assert page.status_code == 503 and "recovery mode" in page.text and words in page.text


async def test_a_board_whose_parts_do_not_answer_boots_into_recovery():
    path = scratch("flipwalker-recovery-parts.json")
    with open(path, "w") as f:
        f.write('{"token": "abcdefgh-123", "wifi": {"mode": "ap", "ssid": "robot", "password": "robot-pass", '
                '"ap_password": "robot-pass"}}')
    board(imus=())
    fake_machine.devices.clear()  # no INA226, no IMUs: the I2C bus is empty
    mode, app, reason, wifi = main.boot(path, PANEL, None)
    assert mode == "recovery" and reason.startswith("hardware: OSError") and wifi["ssid"] == "robot"
    assert fake_machine.pwms[25].duty_u16() == 0


def test_the_station_is_rejoined_with_backoff():
    import fake_network

    fake, _ = board()
    fake_network.reachable.clear()
    fake_network.reachable["lab"] = "lab-password"
    address, keeper = main.connect({"mode": "sta", "ssid": "lab", "password": "lab-password", "timeout_s": 2,
                                    "ap_password": "fallback-pass"})
    station = fake_network.interfaces[fake_network.STA_IF]
    assert address == "10.0.0.42" and station.isconnected()
    fake_network.reachable.clear()  # the access point goes away
    station.joined = None
    tries = []
    for second in range(0, 200):
        if keeper.poll(second * 1000):
            tries.append(second)
    gaps = [b - a for a, b in zip(tries, tries[1:])]
    assert tries[0] == 1 and gaps[:5] == [2, 4, 8, 16, 32] and max(gaps) == main.BACKOFF_S[1], tries
    fake_network.reachable["lab"] = "lab-password"  # back
    assert keeper.poll(300 * 1000) and station.isconnected()
    assert not keeper.poll(300500)  # seen joined: the wait starts from the first again
    station.joined = None
    assert not keeper.poll(301 * 1000) and keeper.poll(302 * 1000)
