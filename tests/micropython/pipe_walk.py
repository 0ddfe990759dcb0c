"""One flip-walk cycle inside MicroPython by the bundle's own body, drivers and shared gait, on the twin
over run.mjs's --pipe (pipe_machine): the loop main.control_loop runs (a tick, then sleep out the period),
without HTTP. MicroPython-safe."""

import clock
import config
import pipe_machine
from body import from_config
from flipwalker import protocol
from flipwalker.gait.sequencer import Sequencer

STEP = {"cmd": "step", "direction": "forward"}
STEP_TICKS = 1000  # 20 s at 50 Hz: a step that takes longer has failed (experiments.harness.STEP_TIMEOUT_S)


def test_walk_one_cycle():
    clock.ticks_ms, clock.sleep_ms = pipe_machine.ticks_ms, pipe_machine.sleep_ms
    settings = config.load("config.json")
    body = from_config(settings)
    for segment in ("a", "b"):  # as main.build: start from a known angle
        body.set_leg(segment, 0.0)
    sequencer = Sequencer(body, settings["gait"] or None)
    period = 1000 // settings["gait_hz"]
    pipe_machine.ask("start")
    outcome, flips = protocol.DONE, 0
    while flips < 4 and outcome == protocol.DONE:
        sequencer.start(protocol.parse_command(STEP))
        outcome, ticks = None, 0
        while outcome is None and ticks < STEP_TICKS:
            start = clock.ticks_ms()
            outcome = sequencer.tick()
            clock.sleep_ms(max(0, period - clock.ticks_diff(clock.ticks_ms(), start)))
            ticks += 1
        outcome = outcome or "failed: timeout"
        flips += 1
    pipe_machine.ask("done", outcome, flips, sequencer.flips_ok, sequencer.flips_failed)
    assert outcome == protocol.DONE, outcome
