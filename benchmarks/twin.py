"""Twin speed: simulated seconds per wall second while flip-walking, and what the Python layer costs.

Pinned to one core. The flip-walk runs the real Twin + Sequencer (two cycles of Model L on the floor),
timed with nothing else attached. A second, untimed run of the same seed (bit-for-bit the same walk)
records the state, the joint's branch and the controls at every gait tick; the bare loop then starts each
tick from that recorded state and steps the same compiled model with a plain `for` loop of
`mujoco.mj_step`, one call per step (only the stepping is timed), so both see the same contacts.
Times are this thread's CPU time (what the seconds of a dedicated core would be: a shared machine
deschedules us, and CPU time does not count that) and wall time beside it. Prints the best of N and the
spread, and the ratios against the targets. Last, the machine's own speed: how long a box resting on a
plane takes per step. Machines differ about 2x, so the real-time factor is compared as
`real_time_factor x box_step_us / 3.3` (the figure on a machine whose box steps in 3.3 us; target >= 200),
beside `twin_over_bare` (target <= 1.35). `--json` prints those figures as one object.
"""

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from flipwalker import experiments  # noqa: E402
from flipwalker.design.params import MODEL_L  # noqa: E402
from flipwalker.versions import stamped  # noqa: E402

STEP = {"cmd": "step", "direction": "forward"}


def walk(cycles, seed, hook=None):
    """Flip-walk `cycles` cycles; returns (run, sim s, (cpu s, wall s), outcomes)."""
    run = experiments.Run(MODEL_L, seed=seed, frame_hook=hook)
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
    k = run.loop.steps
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


REFERENCE_BOX_US = 3.3  # the box step of the machine the targets are stated for, us
TARGET_RTF, TARGET_OVER_BARE = 200.0, 1.35


def measure(cycles=2, seed=0, repeats=5):
    """The figures as a dict (CPU time, best of `repeats`)."""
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
    box = reference_step()
    twin_cpu, bare_cpu = min(t[0] for t in twin_times), min(t[0] for t in bare_times)
    rtf = sim / twin_cpu
    return {
        "model": "L", "cycles": cycles, "seed": seed, "repeats": repeats, "timestep_s": timed.twin.timestep,
        "flips_done": sum(o == "done" for o in outcomes), "flips": len(outcomes), "sim_seconds": sim,
        "real_time_factor": rtf, "box_step_us": 1e6 * box,
        "real_time_factor_at_reference": rtf * 1e6 * box / REFERENCE_BOX_US,
        "twin_step_us": 1e6 * twin_cpu / steps, "bare_step_us": 1e6 * bare_cpu / (len(log) * run.loop.steps),
        "twin_over_bare": (twin_cpu / steps) / (bare_cpu / (len(log) * run.loop.steps)),
        "twin_cpu_s": [t[0] for t in twin_times], "bare_cpu_s": [t[0] for t in bare_times],
        "twin_wall_s": [t[1] for t in twin_times], "bare_wall_s": [t[1] for t in bare_times],
    }


def report(r):
    print("flip-walking, Model L, %d cycles, seed %d, one core, best of %d, timestep %.1f ms, %d flips done of %d"
          % (r["cycles"], r["seed"], r["repeats"], 1e3 * r["timestep_s"], r["flips_done"], r["flips"]))
    print("  simulated %.2f s in %.3f s CPU: %.0fx real time" % (r["sim_seconds"], min(r["twin_cpu_s"]),
                                                             r["real_time_factor"]))
    print("  twin (physics + gait + sensors + power + joint switch): %6.1f us/step; %s"
          % (r["twin_step_us"], _spread(r["twin_cpu_s"])))
    print("  bare mujoco.mj_step loop, same model and states:       %6.1f us/step; %s"
          % (r["bare_step_us"], _spread(r["bare_cpu_s"])))
    print("  twin / bare step time: %.2fx (target <= %.2fx)" % (r["twin_over_bare"], TARGET_OVER_BARE))
    print("  wall time of the twin: %s" % _spread(r["twin_wall_s"]))
    print("this machine: a box resting on a plane steps in %.2f us (CPU)" % r["box_step_us"])
    print("  real time factor x box step / %.1f us: %.0fx (target >= %.0fx)"
          % (REFERENCE_BOX_US, r["real_time_factor_at_reference"], TARGET_RTF))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    result = measure(args.cycles, args.seed, args.repeats)
    if args.json:
        print(json.dumps(stamped(result)))
    else:
        report(result)
