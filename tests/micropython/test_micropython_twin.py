"""The control loop inside MicroPython against the twin: the bundle's body, drivers and shared gait run in
MicroPython 1.27's WebAssembly port, their pins and bus forwarded over a pipe to a SITL board on the twin
(pipe_board.py), and walk a cycle as far as the twin's own gait walks it."""

import pipe_board
import wasm
from flipwalker.design.params import MODEL_L
from flipwalker.experiments.harness import Conditions, under
from flipwalker.experiments.walk import run_flip
from needs import unavailable


def test_the_control_loop_inside_micropython_walks_a_cycle_on_the_twin():
    try:
        wasm.node()
    except wasm.Missing as missing:
        unavailable(str(missing))
    walked, process = pipe_board.walk(MODEL_L, seed=0)
    assert process.returncode == 0 and "PASS pipe_walk.test_walk_one_cycle" in process.output, process.output[-3000:]
    assert "MicroPython v1.27" in process.output
    with under(Conditions(spread=True)):  # the seed draws the robot, as the SITL session's
        twin = run_flip(MODEL_L, cycles=1, seed=0).as_dict()
    assert (walked["flips_ok"], walked["flips_failed"], walked["outcome"]) == (4, 0, "done"), walked
    assert walked["trial"] == twin["trial"]
    assert abs(walked["advance_per_cycle_m"] / twin["advance_per_cycle_m"] - 1) < 0.05
    assert walked["pipe"]["requests"] > 5 * walked["sim_seconds"] * 50  # pins and registers, every tick
