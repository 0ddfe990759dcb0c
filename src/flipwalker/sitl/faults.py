"""Faults at the board's edge, each injected FAULT_AT_S into a motion, and what the firmware does then.

An operator (a ground task, as in sitl.ground) flip-walks or drives through the API; the fault comes at
FAULT_AT_S board seconds in (a walk's second flip is in the air, a drive is rolling); the firmware is
watched for OBSERVE_S more. The report measures its answer against what firmware/README.md promises:
when the running command ended and how, when the wheels were at 0, the reason
in status, and, after a watchdog reset, when the board answered again and in which state. The
operator's modules load when it runs: the command line lists FAULTS without loading the experiments.
"""

import asyncio

from flipwalker import protocol

FAULT_AT_S = 1.0
OBSERVE_S = 3.0
DRIVE = {"cmd": "drive", "left": 0.6, "right": 0.6, "duration": 1.0}  # refreshed while it runs
WORN_OHMS = 0.8  # a worn cell's extra internal resistance: it sags below 3.3 V under the servos' current
STRETCH_S = 0.03  # loop_overrun: one IMU read takes this long (clock stretching), more than a 20 ms tick


def _imu_nack(board):
    board.nack.add(board.imu_address["a"])


def _imu_stuck(board):
    chip = board.devices[board.imu_address["a"]]
    last = chip.sample()
    chip.sample = lambda: last


def _brownout(board):
    board.worn_ohms = WORN_OHMS


def _servo_stall(board):
    twin = board.twin
    board.stalled.add("a")
    twin.set_leg("a", max(-twin.leg_limit, min(twin.leg_limit, twin.true_leg_angle("a"))))


def _loop_overrun(board):
    board.stretch[board.imu_address["a"]] = STRETCH_S


def _wifi_lost(board):
    board.radio.up = False


def _hang(board):
    board.stretch[board.imu_address["a"]] = None


FAULTS = {  # name: (what happens, the operator's scenario, inject(board))
    "imu_nack": ("segment a's MPU-6050 stops acknowledging on the bus", "walk", _imu_nack),
    "imu_stuck": ("segment a's MPU-6050 keeps answering its last sample", "walk", _imu_stuck),
    "brownout": ("the cell wears to %.1f ohm more: it sags under the servos' current" % WORN_OHMS, "walk",
                 _brownout),
    "servo_stall": ("segment a's servo stops where it is, whatever its pulses say", "walk", _servo_stall),
    "loop_overrun": ("every read of segment a's MPU-6050 takes %d ms: each tick overruns its 20 ms"
                     % round(STRETCH_S * 1000), "walk", _loop_overrun),
    "wifi_lost": ("the Wi-Fi link drops mid-drive, and the operator's requests with it", "drive", _wifi_lost),
    "watchdog_reset": ("a read of segment a's MPU-6050 never returns mid-flip: the loop hangs", "walk", _hang),
}


class Watch:
    """After each physics advance from `since` on: when the wheels were first both at 0."""

    def __init__(self, twin, since):
        self.twin, self.since, self.wheels_zero_at = twin, since, None
        self._wheels = [twin.model.actuator(n).id for n in ("wheel_left", "wheel_right")]

    def __call__(self):
        now = self.twin.now()
        if now >= self.since and self.wheels_zero_at is None and not any(self.twin.data.ctrl[i] for i in self._wheels):
            self.wheels_zero_at = now


async def _walked(link, clock, report):
    """Steps until one does not end done, or the fault's window is over; the last outcome and when."""
    from flipwalker.experiments.harness import STEP
    from flipwalker.sitl import ground

    lease, end = None, clock.now() + FAULT_AT_S + OBSERVE_S
    while clock.now() < end:
        outcome, lease = await ground.command(link, clock, STEP, lease)
        report["outcome"], report["outcome_at"] = outcome, clock.now()
        if outcome != protocol.DONE:
            return


async def _driven(link, clock, report):
    """Drive on, refreshing the command (a sign of life) every keepalive period, till the window is over."""
    from flipwalker.sitl.ground import KEEPALIVE_S

    lease, end = None, clock.now() + FAULT_AT_S + OBSERVE_S
    while clock.now() < end:
        status, record = await link.request("POST", "/api/command", dict(DRIVE, **({protocol.LEASE: lease} if lease else {})))
        lease = record.get("lease", lease)
        report["outcome"], report["outcome_at"] = "%d %s" % (status, record["status"]), clock.now()
        await asyncio.sleep(KEEPALIVE_S)


async def operate(session, link, name, report):
    """The operator's scenario with the fault `name` injected FAULT_AT_S in; fills `report`."""
    board, clock = session.board, session.clock
    await link.ready(clock)
    report["at"], report["boot_at"] = clock.now() + FAULT_AT_S, clock.boot_at
    watch = report["watch"] = Watch(session.twin, report["at"])
    clock.listeners.append(watch)

    async def inject():
        await asyncio.sleep(FAULT_AT_S)
        FAULTS[name][2](board)

    asyncio.get_running_loop().create_task(inject())
    try:
        await (_walked if FAULTS[name][1] == "walk" else _driven)(link, clock, report)
    except OSError as error:  # the link is gone: the operator can only wait
        report["link"] = "lost: %s" % (error,)
    while clock.now() < report["at"] + OBSERVE_S:
        await asyncio.sleep(protocol.DEADMAN_S / 3)
    report["last_error"] = session.controller().last_error
    board.power_off("the fault's window is over")


async def answer_after_reset(session, link, report):
    """After a reset: when the firmware answers again, and what it says."""
    status = await link.ready(session.clock)
    report["answers_at"] = session.clock.now()
    report["after_reset"] = {k: status[k] for k in ("mode", "estop", "legs", "last_error", "current")}
    session.board.power_off("answered after the reset")


def summary(report, board):
    """The report with its times as seconds after the fault, and the board's side."""
    at = report.pop("at", None)
    watch = report.pop("watch", None)

    def after(t):
        return None if t is None or at is None else round(t - at, 6)

    out = {"fault": report["fault"], "what": report["what"], "at_s": at and round(at - report["boot_at"], 6)}
    out["outcome"] = report.get("outcome")
    out["outcome_after_s"] = after(report.get("outcome_at"))
    out["link"] = report.get("link", "up")
    out["wheels_zero_after_s"] = after(watch and watch.wheels_zero_at)
    out["last_error"] = report.get("last_error")
    resets = [h["t"] for h in board.halts if h["reboot"]]
    out["reset_after_s"] = after(resets[0]) if resets else None
    out["answers_after_s"] = after(report.get("answers_at"))
    out["after_reset"] = report.get("after_reset")
    out["boots"], out["longest_feed_gap_s"] = board.boots, round(board.longest_gap_s, 6)
    return out
