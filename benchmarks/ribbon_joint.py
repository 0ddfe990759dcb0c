"""The ribbon joint (sim.ribbon) beside the datasheet twin's switched rolling equality, Model L, seed 0, nominal.

For each joint: a two-cycle flip-walk (speed, flips, the joint's error at every gait tick: the ribbon's gap and
slip apart, the cables' largest tension and what their dampers took), the ledge climb (experiments.climb's
search, `flipwalker run climb`), and the simulation speed (benchmarks/twin.py's figures, best of `--repeats`).
A joint is "datasheet" or "K,C": ribbon_stiffness N/m, ribbon_damping N s/m (ranges in sim.profile).
`--json` prints one object per joint.
"""

import argparse
import json

import numpy as np
from twin import measure as twin_figures

from flipwalker.design.params import MODEL_L
from flipwalker.experiments.climb import measured_climbing_height
from flipwalker.experiments.harness import Conditions, under
from flipwalker.experiments.walk import run_flip
from flipwalker.sim import profile as profiles


def _profile(joint):
    if joint == "datasheet":
        return dict(profiles.DATASHEET)
    k, c = (float(v) for v in joint.split(","))
    return {**profiles.DATASHEET, "ribbon_stiffness": k, "ribbon_damping": c}


def _tension(model, data):
    """Each cable tendon's tension, N, as MuJoCo's pull-only cable has it (sim.ribbon), and its spring's."""
    stretch = data.ten_length - model.tendon_lengthspring[:, 1]
    spring = np.where(stretch > 0, model.tendon_stiffness * stretch, 0.0)
    damper = model.tendon_damping * data.ten_velocity
    root = np.sqrt(np.where(damper <= 0, spring ** 2 + damper ** 2, 4 * spring ** 2 + damper ** 2)) + 1e-30
    pull = spring * (1 + np.where(damper <= 0, damper, 2 * damper) / root)
    return np.where(spring > 0, pull, 0.0), spring


def walk(joint, seed=0):
    """The two-cycle flip-walk on the floor, the joint watched at every gait tick (20 ms)."""
    ticks = []

    def hook(twin):
        offsets = twin.joint.offsets(twin.data) if hasattr(twin.joint, "offsets") else (0.0, 0.0)
        pull, spring = _tension(twin.model, twin.data)
        lost = float(((pull - spring) * twin.data.ten_velocity).sum()) if len(pull) else 0.0
        ticks.append((twin.joint.error(twin.data), *offsets, float(pull.max(initial=0.0)), lost))

    with under(Conditions(profile=_profile(joint))):
        result = run_flip(MODEL_L, cycles=2, seed=seed, frame_hook=hook)
    t = np.array(ticks)
    return {"speed_bl_per_s": result.speed_bl_per_s, "flips_ok": result.flips_ok,
            "flips_failed": result.flips_failed, "outcome": result.outcome,
            "max_joint_error_m": result.max_joint_error_m,  # RobotBody's, sampled once per 20 ms window
            "tick_error_m": {"max": float(t[:, 0].max()), "p50": float(np.median(t[:, 0])),
                             "p99": float(np.percentile(t[:, 0], 99)),
                             "share_over_1mm": float((t[:, 0] > 1e-3).mean())},
            "gap_m": [float(t[:, 1].min()), float(t[:, 1].max())], "max_abs_slip_m": float(np.abs(t[:, 2]).max()),
            "max_tension_n": float(t[:, 3].max()), "damper_loss_j": float(t[:, 4].sum() * 0.02)}


def speed(joint, repeats):
    """benchmarks/twin.py's figures for this joint."""
    with under(Conditions(profile=_profile(joint))):
        r = twin_figures(2, 0, repeats)
    return {k: r[k] for k in ("real_time_factor", "twin_step_us", "bare_step_us", "box_step_us",
                              "real_time_factor_at_reference")}


def climb(joint):
    with under(Conditions(profile=_profile(joint))):
        found = measured_climbing_height(MODEL_L, seed=0)
    return {k: found[k] for k in ("climb_height_m", "failed_height_m", "failure")}


def _line(row) -> str:
    """One joint's figures in a line, beside this machine's reference (the box's step)."""
    w, s, c = row["walk"], row["speed"], row["climb"]
    climbed = "" if c is None or c["climb_height_m"] is None else f", climb {1e3 * c['climb_height_m']:.1f} mm"
    return (f"joint {row['joint']}: walk {w['speed_bl_per_s']:.3f} BL/s, {w['flips_ok']} flips ok, "
            f"{w['flips_failed']} failed, joint error max {1e3 * w['tick_error_m']['max']:.2f} mm, median "
            f"{1e3 * w['tick_error_m']['p50']:.2f} mm{climbed}; {s['real_time_factor']:.1f}x real time "
            f"({s['real_time_factor_at_reference']:.0f}x at the reference; box step {s['box_step_us']:.2f} us here)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("joints", nargs="*", default=["datasheet", "1e5,10"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-climb", action="store_true", help="skip the ledge climb (the slowest part)")
    parser.add_argument("--json", action="store_true", help="print one JSON object per joint")
    args = parser.parse_args()
    for name in args.joints:
        row = {"joint": name, "walk": walk(name), "speed": speed(name, args.repeats),
               "climb": None if args.no_climb else climb(name)}
        print(json.dumps(row) if args.json else _line(row), flush=True)
