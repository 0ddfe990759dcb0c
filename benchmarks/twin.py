"""Twin speed: simulated seconds per wall second while flip-walking, and what the Python layer costs.

Pinned to one core. The flip-walk runs the real Twin + Sequencer (two cycles of Model L on the floor),
timed with nothing else attached. A second, untimed run of the same seed (bit-for-bit the same walk)
records the state, the joint's branch and the controls at every gait tick; the bare loop then starts each
tick from that recorded state and steps the same compiled model with a plain `for` loop of
`mujoco.mj_step`, one call per step (only the stepping is timed), so both see the same contacts.
Times are this thread's CPU time (what the seconds of a dedicated core would be: a shared machine
deschedules us, and CPU time does not count that) and wall time beside it. Prints the best of N and the
spread, and the ratios against the targets (>= 100x real time, Twin within 1.5x of bare stepping).
Last, the machine's own speed: how long a box resting on a plane takes per step, and so how fast a
machine must be for the Twin to reach 100x (the ratio of the two costs carries over between machines
only roughly: caches and vector units differ).
"""

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from flipwalker import scenarios  # noqa: E402
from flipwalker.design.params import MODEL_L  # noqa: E402

STEP = {"cmd": "step", "direction": "forward"}


def walk(cycles, seed, hook=None):
    """Flip-walk `cycles` cycles; returns (run, sim s, (cpu s, wall s), outcomes)."""
    run = scenarios.Run(MODEL_L, seed=seed, frame_hook=hook)
    t0, c0, w0 = run.twin.now(), time.thread_time(), time.perf_counter()
    outcomes = [run.command(STEP, timeout=20.0) for _ in range(4 * cycles)]
    return run, run.twin.now() - t0, (time.thread_time() - c0, time.perf_counter() - w0), outcomes


def record(cycles, seed):
    """The same walk, untimed, logging (qpos, qvel, ctrl, branch) at every gait tick."""
    log = []
    run, _, _, _ = walk(cycles, seed, lambda twin: log.append(
        (twin.data.qpos.copy(), twin.data.qvel.copy(), twin.data.ctrl.copy(), twin.joint.branch)))
    return run, log


def bare(run, log):
    """Step from each recorded tick with one mujoco.mj_step call per step; returns (cpu s, wall s)."""
    model, joint = run.twin.model, run.twin.joint
    data = mujoco.MjData(model)
    k = run.steps_per_tick
    cpu = wall = 0.0
    for qpos, qvel, ctrl, branch in log:
        joint.set_branch(branch)
        data.qpos[:], data.qvel[:], data.ctrl[:] = qpos, qvel, ctrl
        c1, w1 = time.thread_time(), time.perf_counter()
        for _ in range(k):
            mujoco.mj_step(model, data)
        cpu += time.thread_time() - c1
        wall += time.perf_counter() - w1
    assert sum(w.number for w in data.warning) == 0, "the bare replay diverged"
    return cpu, wall


REFERENCE = """<mujoco><option timestep="0.0025"/><worldbody><geom type="plane" size="1 1 0.1"/>
<body pos="0 0 0.1"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body></worldbody></mujoco>"""


def reference_step():
    """CPU s per mj_step of a box resting on a plane: this machine's speed, to scale the figures by."""
    model = mujoco.MjModel.from_xml_string(REFERENCE)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 400)  # at rest on its four corners
    best = float("inf")
    for _ in range(5):
        c = time.thread_time()
        mujoco.mj_step(model, data, 20000)
        best = min(best, (time.thread_time() - c) / 20000)
    return best


def _spread(values):
    return "best %.3f, median %.3f, worst %.3f s" % (min(values), sorted(values)[len(values) // 2], max(values))


def main(cycles=2, seed=0, repeats=5):
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    run, log = record(cycles, seed)
    twin_times, bare_times = [], []
    for _ in range(repeats):  # best of N: the machine is shared, the minimum is the code's cost
        timed, sim, times, outcomes = walk(cycles, seed)
        assert (timed.twin.data.qpos == run.twin.data.qpos).all(), "the timed walk is not the recorded one"
        twin_times.append(times)
        bare_times.append(bare(run, log))
    steps = int(round(sim / timed.twin.timestep))
    print("flip-walking, Model L, %d cycles, seed %d, one core, best of %d, timestep %.1f ms, %d flips done of %d"
          % (cycles, seed, repeats, 1e3 * timed.twin.timestep, sum(o == "done" for o in outcomes), len(outcomes)))
    for i, clock in enumerate(("CPU", "wall")):
        twin_s = [t[i] for t in twin_times]
        bare_s = [t[i] for t in bare_times]
        twin_rate, bare_rate = steps / min(twin_s), len(log) * run.steps_per_tick / min(bare_s)
        print("%s time:" % clock)
        print("  simulated %.2f s in %.3f s: %.0fx real time (target >= 100x)" % (sim, min(twin_s), sim / min(twin_s)))
        print("  twin (physics + gait + sensors + power + joint switch): %6.1f us/step; %s"
              % (1e6 / twin_rate, _spread(twin_s)))
        print("  bare mujoco.mj_step loop, same model and states:       %6.1f us/step; %s"
              % (1e6 / bare_rate, _spread(bare_s)))
        print("  bare / twin step rate: %.2fx (target <= 1.5x)" % (bare_rate / twin_rate))
    box = reference_step()
    boxes = min(t[0] for t in twin_times) / steps / box  # a Twin step in box steps
    print("this machine: a box resting on a plane steps in %.2f us (CPU); a Twin step costs %.1f of those,"
          % (1e6 * box, boxes))
    print("  so 100x real time needs a machine that steps that box in %.2f us or less"
          % (1e6 * timed.twin.timestep / 100 / boxes))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    main(args.cycles, args.seed, args.repeats)
