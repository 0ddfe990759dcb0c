"""The shared command layer: ids, queue, one final outcome per command, the lease and its deadman, the
e-stop latch (kept across restarts), low battery with hysteresis.

Driven through a small kinematic Body (the hardware edge) and the real Sequencer, on the body's clock
(the protocol's own 0.6 s deadman and 10 s lease: simulated seconds cost nothing). pytest-free and
MicroPython-safe: tests/micropython runs this module inside MicroPython too.
"""

import math

from flipwalker import protocol
from flipwalker.gait.controller import Controller
from flipwalker.gait.sequencer import Sequencer
from flipwalker.gait.store import ID_BLOCK, FileStore
from kinematic import KinematicBody

DT = 0.02  # the gait rate, 50 Hz
KEEPALIVE_EVERY = 10  # ticks (0.2 s): as often as the panel sends one


class Driver:
    """One client of the controller, as the panel is one: it keeps the lease its first command took, sends
    every command under it, and shows signs of life while run() ticks. Anything else goes to the controller."""

    def __init__(self, controller, holder="tester"):
        self.controller, self.holder, self.lease = controller, holder, None

    def __getattr__(self, name):
        return getattr(self.controller, name)

    def answer(self, obj):
        if self.lease is not None and isinstance(obj, dict) and "lease" not in obj:
            obj = dict(obj)
            obj["lease"] = self.lease
        code, record = self.controller.answer(obj, self.holder)
        if "lease" in record:
            self.lease = record["lease"]
        elif code == 409 and "has ended" in record["reason"]:
            self.lease = None  # as the panel does: the next command takes a new one
        return code, record

    def submit(self, obj):
        return self.answer(obj)[1]

    def keepalive(self):
        if self.lease is not None:
            self.controller.answer({"cmd": "keepalive", "lease": self.lease}, self.holder)


def make(volts=3.9, weak=False, **options):
    """(a Driver over a fresh Controller, its body)."""
    body = KinematicBody(volts, weak)
    return Driver(Controller(body, Sequencer(body), **options)), body


def tick(controller, body, k=0):
    body.advance(DT)
    if isinstance(controller, Driver) and k % KEEPALIVE_EVERY == KEEPALIVE_EVERY - 1:
        controller.keepalive()
    controller.tick()


def run(controller, body, seconds):
    """Tick for `seconds`; a Driver shows signs of life meanwhile, a bare Controller's clients are gone."""
    for k in range(int(round(seconds / DT))):
        tick(controller, body, k)


def run_until_idle(controller, body, limit_s=120.0):
    """Tick until nothing runs or waits; return the body time it took."""
    start = body.t
    k = 0
    while controller.telemetry()["current"] is not None or controller.telemetry()["queue"]:
        assert body.t - start < limit_s, "still busy after %r s" % limit_s
        tick(controller, body, k)
        k += 1
    return body.t - start


def status(controller, record):
    return controller.outcome(record["id"])["status"]


def test_bad_input_is_rejected_with_a_reason_and_nothing_moves():
    controller, body = make()
    bad = [None, 3, "flip", [], {}, {"cmd": 7}, {"cmd": "dance"}, {"cmd": "leg", "segment": "a", "angle": 136},
           {"cmd": "leg", "segment": "a", "angle": -200}, {"cmd": "leg", "segment": "c", "angle": 10},
           {"cmd": "drive", "left": 1.5, "right": 0}, {"cmd": "drive", "left": 0, "right": -1.01},
           {"cmd": "turn", "speed": float("nan")}, {"cmd": "step", "direction": "up"},
           {"cmd": "flip_forward", "steps": 0}, {"cmd": "stop", "now": True}, {"cmd": "leg", "angle": True},
           {"cmd": ["step"]}, {"cmd": {"step": 1}}, {"cmd": "step", "direction": ["forward"]},
           {"cmd": "drive", "left": 10 ** 400, "right": 0}, {"cmd": "turn", "speed": -(10 ** 400)},
           {"cmd": "step", "lease": 7}, {"cmd": "keepalive"}, {"cmd": "release", "lease": "x" * 65},
           {"cmd": "stop", "lease": "no spaces"}]
    ids = []
    for obj in bad:
        code, record = controller.answer(obj)
        assert record["status"] == protocol.REJECTED and record["reason"], obj
        assert code == 400
        ids.append(record["id"])
    assert ids == list(range(1, len(bad) + 1))
    run(controller, body, 0.5)
    assert body.log == []
    assert "out of range" in controller.outcome(8)["reason"]


def test_one_flip_walk_cycle_runs_to_done_through_the_real_sequencer():
    controller, body = make()
    code, record = controller.answer({"cmd": "flip_forward"})  # 4 flips: one cycle
    assert record["status"] == protocol.RUNNING and code == 202
    assert controller.telemetry()["mode"] == "flipping"
    took = run_until_idle(controller, body)
    assert status(controller, record) == protocol.DONE, controller.outcome(record["id"])
    assert body.flips.flips == 4 and body.flips.front == "a"
    assert 1.0 < took < 30
    config = controller.telemetry()["config"]
    assert config["pose"] == "flat" and config["lead"] == "a", config


def test_backward_from_flat_is_refused_at_once_and_a_flip_that_cannot_happen_fails_with_the_sequencers_reason():
    controller, body = make()
    code, back = controller.answer({"cmd": "flip_backward", "steps": 2})
    assert (code, back["status"]) == (409, protocol.REJECTED) and "cannot flip backward from flat" in back["reason"]
    assert body.flips.flips == 0 and controller.telemetry()["mode"] != "error"
    controller.submit({"cmd": "step"})
    run_until_idle(controller, body)
    code, twice = controller.answer({"cmd": "flip_backward", "steps": 2})  # off the stack, then flat
    assert code == 409 and "send steps=1" in twice["reason"]
    back = controller.submit({"cmd": "step", "direction": "backward"})
    run_until_idle(controller, body)
    assert status(controller, back) == protocol.DONE and body.flips.front == "a" and body.flips.flips == 2
    controller, body = make(weak=True)
    flip = controller.submit({"cmd": "step"})
    queued = controller.submit({"cmd": "step"})
    run_until_idle(controller, body)
    out = controller.outcome(flip["id"])
    assert out["status"] == protocol.FAILED and out["reason"] and not out["reason"].startswith("failed"), out
    assert controller.outcome(queued["id"])["status"] == protocol.CANCELLED
    assert controller.telemetry()["mode"] == "error" and out["reason"] in controller.telemetry()["last_error"]


def test_motion_queues_behind_the_running_one_up_to_queue_max():
    controller, body = make()
    first = controller.submit({"cmd": "leg", "segment": "a", "angle": 90})
    waiting = [controller.submit({"cmd": "leg", "segment": "b", "angle": 10.0 * k}) for k in range(protocol.QUEUE_MAX)]
    assert [r["status"] for r in waiting] == [protocol.QUEUED] * protocol.QUEUE_MAX
    code, extra = controller.answer({"cmd": "step"})
    assert extra["status"] == protocol.REJECTED and "queue full" in extra["reason"]
    assert code == 409
    assert controller.telemetry()["queue"] == protocol.QUEUE_MAX
    run_until_idle(controller, body)
    assert status(controller, first) == protocol.DONE
    assert [status(controller, r) for r in waiting] == [protocol.DONE] * protocol.QUEUE_MAX
    assert abs(body.leg_angle("b") - math.radians(10.0 * (protocol.QUEUE_MAX - 1))) < 1e-3


def test_drive_stops_by_itself_when_no_refresh_arrives():
    controller, body = make()
    record = controller.submit({"cmd": "drive", "left": 0.6, "right": 0.6, "duration": 0.5})
    assert record["status"] == protocol.RUNNING
    run(controller, body, 0.2)
    assert body.duty == (0.6, 0.6) and controller.telemetry()["mode"] == "driving"
    run(controller, body, 0.34)
    assert body.duty == (0.0, 0.0), "the deadman did not stop the wheels"
    assert status(controller, record) == protocol.DONE


def test_refreshed_drive_keeps_going_and_each_refresh_gets_its_outcome():
    controller, body = make()
    records = []
    for _ in range(6):  # the panel refreshes every 0.3 s while the button is held
        records.append(controller.submit({"cmd": "turn", "speed": 0.5, "duration": 0.5}))
        run(controller, body, 0.3)
        assert body.duty != (0.0, 0.0)
    assert [status(controller, r) for r in records[:-1]] == [protocol.DONE] * 5
    assert controller.outcome(records[0]["id"])["reason"] == "superseded by #%d" % records[1]["id"]
    run(controller, body, 0.22)  # 0.52 s after the last refresh
    assert body.duty == (0.0, 0.0) and status(controller, records[-1]) == protocol.DONE


def test_stop_cancels_the_running_and_the_waiting_commands():
    controller, body = make()
    running = controller.submit({"cmd": "flip_forward"})
    queued = controller.submit({"cmd": "flip_backward"})
    run(controller, body, 0.1)
    stop = controller.submit({"cmd": "stop"})
    assert stop["status"] == protocol.DONE
    for record in (running, queued):
        out = controller.outcome(record["id"])
        assert (out["status"], out["reason"]) == (protocol.CANCELLED, "stop")
    frozen = dict(body.target)
    run(controller, body, 1.0)
    assert body.target == frozen and body.duty == (0.0, 0.0)
    assert controller.telemetry()["mode"] == "idle"


def test_estop_latches_until_clear():
    controller, body = make()
    driving = controller.submit({"cmd": "drive", "left": 1, "right": 1, "duration": 2})
    controller.submit({"cmd": "estop"})
    assert body.duty == (0.0, 0.0) and status(controller, driving) == protocol.CANCELLED
    telemetry = controller.telemetry()
    assert telemetry["estop"] is True and telemetry["mode"] == "estop"
    for obj in ({"cmd": "drive", "left": 0.2, "right": 0.2}, {"cmd": "step"}, {"cmd": "leg", "segment": "b", "angle": 5}):
        code, record = controller.answer(obj)
        assert record["status"] == protocol.REJECTED and "emergency stop" in record["reason"]
        assert code == 409
    run(controller, body, 0.5)
    assert controller.submit({"cmd": "stop"})["status"] == protocol.DONE  # stop still works, the latch stays
    assert controller.telemetry()["estop"] is True
    assert controller.submit({"cmd": "clear"})["status"] == protocol.DONE
    assert controller.submit({"cmd": "drive", "left": 0.2, "right": 0.2})["status"] == protocol.RUNNING


def test_low_battery_stops_motion_and_refuses_new_motion():
    controller, body = make()
    flip = controller.submit({"cmd": "flip_forward"})
    run(controller, body, 0.2)
    body.volts = protocol.LOW_BATTERY_V - 0.1
    run(controller, body, DT)
    out = controller.outcome(flip["id"])
    assert out["status"] == protocol.CANCELLED and "low battery" in out["reason"]
    assert body.duty == (0.0, 0.0)
    again = controller.submit({"cmd": "drive", "left": 0.5, "right": 0.5})
    assert again["status"] == protocol.REJECTED and "low battery" in again["reason"]
    telemetry = controller.telemetry()
    assert telemetry["mode"] == "error" and "low battery" in telemetry["last_error"]
    assert abs(telemetry["battery"]["v"] - body.volts) < 1e-3
    body.volts = protocol.BATTERY_RESUME_V - 0.05  # the cell recovers a little with the load off: not enough
    run(controller, body, DT)
    reason = controller.submit({"cmd": "step"})["reason"]
    assert "low battery" in reason and ("at %.2f V" % body.volts) in reason  # what the cell reads now
    body.volts = protocol.LOW_BATTERY_V + 0.01
    run(controller, body, DT)
    assert "low battery" in controller.submit({"cmd": "step"})["reason"]
    body.volts = protocol.BATTERY_RESUME_V  # a fresh cell: motion is allowed again
    run(controller, body, DT)
    assert controller.submit({"cmd": "step"})["status"] == protocol.RUNNING
    body.volts = protocol.LOW_BATTERY_V + 0.05  # sagging under load, but above the cut-off: it goes on
    run(controller, body, 0.2)
    assert controller.telemetry()["current"] is not None


def test_an_unreadable_battery_monitor_stops_motion_like_a_flat_cell():
    controller, body = make()
    flip = controller.submit({"cmd": "flip_forward"})

    def off_the_bus():
        raise OSError(19)

    body.battery = off_the_bus
    run(controller, body, DT)
    out = controller.outcome(flip["id"])
    assert out["status"] == protocol.CANCELLED and "battery monitor" in out["reason"], out
    assert "battery monitor" in controller.submit({"cmd": "step"})["reason"]


def test_drive_is_refused_while_a_gait_motion_runs():
    controller, body = make()
    controller.submit({"cmd": "step"})
    record = controller.submit({"cmd": "drive", "left": 0.5, "right": 0.5})
    assert record["status"] == protocol.REJECTED and "busy" in record["reason"]
    assert body.duty == (0.0, 0.0)


def test_a_failing_body_fails_the_command_and_cancels_the_queue():
    controller, body = make()

    def broken(segment, angle):
        raise OSError("servo bus timeout")

    body.set_leg = broken
    first = controller.submit({"cmd": "leg", "segment": "a", "angle": 30})
    later = controller.submit({"cmd": "leg", "segment": "b", "angle": 30})
    run(controller, body, 1.0)
    out = controller.outcome(first["id"])
    assert out["status"] == protocol.FAILED and "servo bus timeout" in out["reason"], out
    assert status(controller, later) in (protocol.CANCELLED, protocol.FAILED)
    assert "servo bus timeout" in controller.telemetry()["last_error"]


def test_every_command_gets_exactly_one_final_outcome():
    controller, body = make()
    menu = [{"cmd": "step"}, {"cmd": "leg", "segment": "a", "angle": 45}, {"cmd": "stop"},
            {"cmd": "drive", "left": 0.3, "right": -0.3, "duration": 0.3}, {"cmd": "estop"}, {"cmd": "clear"},
            {"cmd": "flip_backward", "steps": 1}, {"cmd": "leg", "segment": "b", "angle": 999}, "junk"]
    seed = 12345
    finals, ids = {}, [0]
    for _ in range(400):
        seed = (seed * 1103515245 + 12345) % 2147483648  # a seeded LCG: same run every time
        if seed % 3:
            ids.append(controller.submit(menu[seed % len(menu)])["id"])
        run(controller, body, DT * (seed % 7))
        for command_id in range(1, max(ids) + 1):
            out = controller.outcome(command_id)
            if out is None:
                continue
            if command_id in finals:
                assert out == finals[command_id], "a final outcome changed: %r -> %r" % (finals[command_id], out)
            elif out["status"] in protocol.FINAL:
                finals[command_id] = out
    ids.append(controller.submit({"cmd": "stop"})["id"])
    for command_id in range(1, max(ids) + 1):
        out = controller.outcome(command_id)
        assert out is None or out["status"] in protocol.FINAL, out


def test_old_outcomes_are_forgotten_but_the_running_one_is_kept():
    controller, body = make()
    running = controller.submit({"cmd": "flip_forward"})
    for _ in range(protocol.OUTCOMES_KEPT + 10):
        controller.submit({"cmd": "nope"})
    assert controller.outcome(2) is None  # the oldest rejected ones are gone
    assert controller.outcome(running["id"])["status"] == protocol.RUNNING
    assert controller.outcome(10 ** 6) is None


def test_telemetry_has_exactly_the_protocol_fields_with_legs_in_degrees():
    controller, body = make()
    controller.submit({"cmd": "leg", "segment": "a", "angle": -60})
    run_until_idle(controller, body)
    telemetry = controller.telemetry()
    assert sorted(telemetry) == sorted(protocol.TELEMETRY_FIELDS)
    assert abs(telemetry["legs"]["a"] + 60) < 0.01
    assert telemetry["imu"]["a"]["acc"] == [0.0, 0.0, 9.81]
    assert telemetry["current"] is None and telemetry["estop"] is False and telemetry["mode"] == "idle"
    lease = telemetry["lease"]
    assert lease["tag"] == controller.lease[:4] and lease["holder"] == "tester", lease
    assert lease["idle_s"] < 0.3 and abs(lease["idle_s"] + lease["expires_s"] - protocol.LEASE_IDLE_S) < 0.01


def test_the_configuration_estimate_follows_the_robot_while_idle():
    controller, body = make()
    run(controller, body, 0.5)
    assert controller.telemetry()["config"]["pose"] == "flat"
    body.flips.pitch["b"] = math.pi  # someone turns segment b over onto a by hand
    run(controller, body, 0.5)
    config = controller.telemetry()["config"]
    assert (config["pose"], config["top"]) == ("stacked", "b"), config


# -- the lease and its deadman --------------------------------------------------------------------------


def bare(volts=3.9, **options):
    """A Controller with no Driver: each test plays its clients by hand."""
    body = KinematicBody(volts)
    return Controller(body, Sequencer(body), **options), body


def ticks_until(controller, body, condition, limit_s):
    """Tick (no sign of life from anyone) until condition(); return the body time it took."""
    start = body.t
    while not condition():
        assert body.t - start < limit_s, "not within %r s" % limit_s
        body.advance(DT)
        controller.tick()
    return body.t - start


def test_the_first_motion_takes_the_lease_and_a_second_client_cannot_drive_or_clear():
    controller, body = bare()
    code, mine = controller.answer({"cmd": "drive", "left": 0.5, "right": 0.5, "duration": 2}, "10.0.0.2")
    assert code == 202 and len(mine["lease"]) >= 16, mine
    lease = mine["lease"]
    assert controller.outcome(mine["id"]).get("lease") is None  # the ID is never in a record others can read
    for obj in ({"cmd": "drive", "left": -1, "right": -1}, {"cmd": "clear"}, {"cmd": "step"},
                {"cmd": "leg", "segment": "a", "angle": 30, "lease": "someone-elses-lease"},
                {"cmd": "keepalive", "lease": "guessed-lease-id"}, {"cmd": "release", "lease": "guessed"}):
        code, theirs = controller.answer(obj, "10.0.0.3")
        assert code == 409 and "lease held by 10.0.0.2" in theirs["reason"], (obj, theirs)
        assert "lease" not in theirs
    assert body.duty == (0.5, 0.5)
    assert controller.telemetry()["lease"]["holder"] == "10.0.0.2"
    code, again = controller.answer({"cmd": "turn", "speed": 0.3, "lease": lease}, "10.0.0.2")
    assert code == 202 and "lease" not in again and body.duty == (-0.3, 0.3)


def test_estop_needs_no_lease_latches_for_everyone_and_only_the_holder_clears_it():
    controller, body = bare()
    lease = controller.submit({"cmd": "drive", "left": 0.5, "right": 0.5}, "holder")["lease"]
    code, stop = controller.answer({"cmd": "estop"}, "bystander")
    assert code == 200 and body.duty == (0.0, 0.0)
    code, refused = controller.answer({"cmd": "clear"}, "bystander")
    assert code == 409 and "lease held by holder" in refused["reason"]
    assert controller.telemetry()["estop"] is True
    assert controller.answer({"cmd": "clear", "lease": lease}, "holder")[0] == 200
    assert controller.telemetry()["estop"] is False


def test_stop_needs_no_lease_and_ends_nobodys_lease():
    controller, body = bare()
    lease = controller.submit({"cmd": "drive", "left": 0.5, "right": 0.5})["lease"]
    assert controller.answer({"cmd": "stop"}, "bystander")[0] == 200 and body.duty == (0.0, 0.0)
    assert controller.answer({"cmd": "step"}, "bystander")[0] == 409
    assert controller.answer({"cmd": "step", "lease": lease})[0] == 202


def test_a_released_lease_is_free_for_the_next_client_and_its_id_is_dead():
    controller, body = bare()
    first = controller.submit({"cmd": "leg", "segment": "a", "angle": 40}, "one")["lease"]
    assert controller.answer({"cmd": "release", "lease": first})[0] == 200
    assert controller.telemetry()["lease"] is None
    code, record = controller.answer({"cmd": "leg", "segment": "a", "angle": 10, "lease": first}, "one")
    assert code == 409 and "has ended" in record["reason"]
    code, record = controller.answer({"cmd": "keepalive", "lease": first}, "one")
    assert code == 409 and "has ended" in record["reason"]
    code, second = controller.answer({"cmd": "clear"}, "two")
    assert code == 200 and second["lease"] != first
    assert controller.telemetry()["lease"]["holder"] == "two"


def test_the_lease_ends_after_lease_idle_s_without_a_command_from_its_holder():
    controller, body = bare()
    lease = controller.submit({"cmd": "clear"}, "one")["lease"]
    run(controller, body, protocol.LEASE_IDLE_S - 1.0)
    assert controller.answer({"cmd": "keepalive", "lease": lease})[0] == 200  # a sign of life renews it
    controller.telemetry()
    controller.outcome(1)  # reading is never a sign of life
    run(controller, body, protocol.LEASE_IDLE_S - 0.1)
    assert controller.telemetry()["lease"]["tag"] == lease[:4]
    run(controller, body, 0.2)
    assert controller.telemetry()["lease"] is None
    code, record = controller.answer({"cmd": "step"}, "two")
    assert code == 202 and record["lease"] != lease


def test_a_drive_whose_client_is_gone_stops_at_the_deadman_not_at_its_duration():
    controller, body = bare()
    record = controller.submit({"cmd": "drive", "left": 0.6, "right": 0.6, "duration": protocol.MAX_DRIVE_S})
    for _ in range(5):
        controller.telemetry()  # someone watching is no sign of life
    took = ticks_until(controller, body, lambda: body.duty == (0.0, 0.0), 2.0)
    assert protocol.DEADMAN_S <= took <= protocol.DEADMAN_S + DT + 1e-9, took
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.CANCELLED and out["reason"].startswith("deadman"), out


def test_keepalives_keep_a_drive_going_for_its_whole_duration():
    controller, body = make()
    record = controller.submit({"cmd": "drive", "left": 0.6, "right": 0.6, "duration": protocol.MAX_DRIVE_S})
    run(controller, body, protocol.MAX_DRIVE_S - 0.1)
    assert body.duty == (0.6, 0.6)
    run(controller, body, 0.12)
    assert body.duty == (0.0, 0.0) and status(controller, record) == protocol.DONE


def test_a_flip_sequence_whose_client_is_gone_stops_at_the_end_of_the_current_flip():
    controller, body = bare()
    record = controller.submit({"cmd": "flip_forward", "steps": 100})
    waiting = controller.submit({"cmd": "leg", "segment": "a", "angle": 20, "lease": record["lease"]})
    run(controller, body, protocol.DEADMAN_S + 2 * DT)
    assert status(controller, waiting) == protocol.CANCELLED  # what waited is dropped at once
    assert body.flips.turning is not None and body.flips.flips == 0  # the deadman came mid-air: it flies on
    ticks_until(controller, body, lambda: status(controller, record) in protocol.FINAL, 10.0)
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.CANCELLED and "stopped after flip 1/100" in out["reason"], out
    assert body.flips.flips == 1 and body.flips.turning is None
    assert controller.telemetry()["config"]["pose"] == "stacked"
    run(controller, body, 3.0)
    assert body.flips.flips == 1 and controller.telemetry()["current"] is None


def test_keepalives_carry_a_flip_sequence_through_and_a_late_one_does_not_restart_it():
    controller, body = make()
    record = controller.submit({"cmd": "flip_forward", "steps": 2})
    run_until_idle(controller, body)
    assert status(controller, record) == protocol.DONE and body.flips.flips == 2
    record = controller.submit({"cmd": "flip_forward", "steps": 2})
    bare_controller = controller.controller
    ticks_until(bare_controller, body, lambda: status(controller, record) in protocol.FINAL, 10.0)
    controller.keepalive()  # back too late: the sequence has ended
    run(controller, body, 1.0)
    assert body.flips.flips == 3 and status(controller, record) == protocol.CANCELLED


def test_release_stops_the_holders_motion_like_the_deadman():
    controller, body = bare()
    lease = controller.submit({"cmd": "drive", "left": 0.6, "right": 0.6})["lease"]
    controller.answer({"cmd": "release", "lease": lease})
    controller.tick()
    assert body.duty == (0.0, 0.0)


# -- what outlives a restart ------------------------------------------------------------------------------


def scratch(name):
    try:
        import tempfile
        folder = tempfile.gettempdir()
    except ImportError:
        folder = "/tmp"
    path = folder + "/" + name
    try:
        import os
        os.remove(path)
    except OSError:
        pass
    return path


def test_the_estop_and_the_ids_survive_a_restart():
    store = FileStore(scratch("flipwalker-state-test.json"))
    controller, body = bare(store=store)
    records = [controller.submit({"cmd": "stop"}) for _ in range(3)]
    controller.submit({"cmd": "estop"})
    restarted, body = bare(store=FileStore(store.path))
    assert restarted.telemetry()["estop"] is True
    code, refused = restarted.answer({"cmd": "step"})
    assert code == 409 and "emergency stop" in refused["reason"]
    assert refused["id"] > records[-1]["id"] + 1  # never a number that named another command before
    assert restarted.outcome(records[0]["id"]) is None
    cleared = restarted.submit({"cmd": "clear"})
    again, body = bare(store=FileStore(store.path))
    assert again.telemetry()["estop"] is False and again.submit({"cmd": "stop"})["id"] > cleared["id"]


def test_ids_stay_unique_past_a_reserved_block():
    store = FileStore(scratch("flipwalker-state-block.json"))
    controller, body = bare(store=store)
    last = [controller.submit({"cmd": "stop"})["id"] for _ in range(ID_BLOCK + 5)][-1]
    restarted, body = bare(store=FileStore(store.path))
    assert restarted.submit({"cmd": "stop"})["id"] > last


def test_ids_after_an_unreadable_state_file_are_past_every_id_before_it():
    path = scratch("flipwalker-state-lost.json")
    controller, body = bare(store=FileStore(path))
    last = [controller.submit({"cmd": "stop"})["id"] for _ in range(ID_BLOCK + 5)][-1]
    with open(path, "w") as f:
        f.write("{not json")
    restarted, body = bare(store=FileStore(path))
    first = restarted.submit({"cmd": "stop"})["id"]
    assert first > last and first < 2 ** 53  # the ids before it are unknown; a JSON number still


def test_an_unreadable_state_file_latches_the_estop_and_says_why():
    path = scratch("flipwalker-state-corrupt.json")
    with open(path, "w") as f:
        f.write("{not json")
    controller, body = bare(store=FileStore(path))
    telemetry = controller.telemetry()
    assert telemetry["estop"] is True and "state unreadable" in telemetry["last_error"]
    assert controller.answer({"cmd": "step"})[0] == 409


def test_a_store_that_cannot_write_keeps_the_robot_running_and_says_so():
    class Full:
        def load(self):
            return {}

        def save(self, state):
            raise OSError(28)  # ENOSPC

    controller, body = bare(store=Full())
    assert "state not saved" in controller.telemetry()["last_error"]
    code, record = controller.answer({"cmd": "estop"})  # it latches (in memory) and says it was not saved
    assert code == 200 and controller.telemetry()["estop"] is True
    assert record["reason"].startswith("latched, but not saved: a restart would clear it")
    code, record = controller.answer({"cmd": "clear"})
    assert code == 200 and record["reason"].startswith("cleared, but not saved")
    lease = controller.submit({"cmd": "estop"})
    assert controller.telemetry()["estop"] is True and lease["status"] == protocol.DONE


def test_stack_flips_forward_until_b_lies_on_the_wheeled_segment_from_every_pose_of_the_cycle():
    for before, more in ((0, 1), (1, 0), (2, 3), (3, 2)):  # flat a leading, b on a, flat b leading, a on b
        controller, body = make()
        if before:
            controller.submit({"cmd": "flip_forward", "steps": before})
            run_until_idle(controller, body)
        record = controller.submit({"cmd": "stack"})
        run_until_idle(controller, body)
        assert status(controller, record) == protocol.DONE, controller.outcome(record["id"])
        assert body.flips.flips == before + more, (before, body.flips.flips)
        config = controller.telemetry()["config"]
        assert (config["pose"], config["top"]) == ("stacked", "b"), (before, config)
        back = controller.submit({"cmd": "step", "direction": "backward"})  # a step back lays b flat behind a
        run_until_idle(controller, body)
        assert status(controller, back) == protocol.DONE and body.flips.front == "a"


def test_stack_takes_no_argument_and_stops_after_the_flip_in_the_air_without_signs_of_life():
    controller, body = make()
    for bad in ({"cmd": "stack", "steps": 1}, {"cmd": "stack", "top": "b"}, {"cmd": "stack", "lease": 3}):
        code, record = controller.answer(bad)
        assert (code, record["status"]) == (400, protocol.REJECTED) and record["reason"], bad
    assert "takes no argument 'steps'" in controller.outcome(1)["reason"]
    run(controller, body, 0.5)
    assert body.log == [] and body.flips.flips == 0
    controller.submit({"cmd": "flip_forward", "steps": 2})  # flat with b leading: the stack is three flips
    run_until_idle(controller, body)
    record = controller.submit({"cmd": "stack"})
    ticks_until(controller.controller, body, lambda: status(controller, record) in protocol.FINAL, 10.0)  # no
    # sign of life from here on
    out = controller.outcome(record["id"])
    assert out["status"] == protocol.CANCELLED and "stopped after flip 1/3" in out["reason"], out
    assert body.flips.flips == 3 and controller.telemetry()["config"]["pose"] == "stacked"
