"""The shared command layer: ids, queue, one final outcome per command, deadman, e-stop latch, low battery.

Driven through a small kinematic Body (the hardware edge) and the real Sequencer. pytest-free and
MicroPython-safe: tests/micropython runs this module inside MicroPython too.
"""

import math

from flipwalker import protocol
from flipwalker.gait.controller import Controller
from flipwalker.gait.sequencer import Sequencer
from kinematic import KinematicBody

DT = 0.02  # the gait rate, 50 Hz


def make(volts=3.9, weak=False):
    body = KinematicBody(volts, weak)
    return Controller(body, Sequencer(body)), body


def run(controller, body, seconds):
    for _ in range(int(round(seconds / DT))):
        body.advance(DT)
        controller.tick()


def run_until_idle(controller, body, limit_s=120.0):
    """Tick until nothing runs or waits; return the body time it took."""
    start = body.t
    while controller.telemetry()["current"] is not None or controller.telemetry()["queue"]:
        assert body.t - start < limit_s, "still busy after %r s" % limit_s
        body.advance(DT)
        controller.tick()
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
           {"cmd": ["step"]}, {"cmd": {"step": 1}}, {"cmd": "step", "direction": ["forward"]}]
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
    body.volts = 3.8  # a fresh cell: motion is allowed again
    run(controller, body, DT)
    assert controller.submit({"cmd": "step"})["status"] == protocol.RUNNING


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
    finals = {}
    for _ in range(400):
        seed = (seed * 1103515245 + 12345) % 2147483648  # a seeded LCG: same run every time
        if seed % 3:
            controller.submit(menu[seed % len(menu)])
        run(controller, body, DT * (seed % 7))
        for command_id in range(1, controller._next_id):
            out = controller.outcome(command_id)
            if out is None:
                continue
            if command_id in finals:
                assert out == finals[command_id], "a final outcome changed: %r -> %r" % (finals[command_id], out)
            elif out["status"] in protocol.FINAL:
                finals[command_id] = out
    controller.submit({"cmd": "stop"})
    for command_id in range(1, controller._next_id):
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


def test_the_configuration_estimate_follows_the_robot_while_idle():
    controller, body = make()
    run(controller, body, 0.5)
    assert controller.telemetry()["config"]["pose"] == "flat"
    body.flips.pitch["b"] = math.pi  # someone turns segment b over onto a by hand
    run(controller, body, 0.5)
    config = controller.telemetry()["config"]
    assert (config["pose"], config["top"]) == ("stacked", "b"), config
