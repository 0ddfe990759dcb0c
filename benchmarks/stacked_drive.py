"""Driving stacked (issue 23): b carried upside down on the wheeled segment a, beside the paper's flat drive
(b dragged behind), in the twin: docs/stacked-driving.md is this script's table.

Each seed is a physical trial (sim.trials: the robot drawn from its parameters' ranges, stones laid anew).
Parts: `straight` 2.5 m at duty 1 on each surface, stacked and flat, with whether b stayed on (the twin's
truth every tick, experiments.drive.carried; and the estimate: a's IMU face up, b's face down);
`transitions` the flips there and back (`stack`; a step back or forward off the stack) and wheels on top;
`turns` differing duties; `backward`; `bumps` a plank of a few mm (up its face, down its far end); `slope` a
10 degree climb, as gravity tilted by 10 degrees (sim.terrain has no slope: on an even plane the two are
the same physics, the IMUs see the same tilt).

    .venv/bin/python benchmarks/stacked_drive.py [--seeds 5] [--models L S] [--terrains floor grass ...]
        [--parts straight transitions turns backward bumps slope] [--json]
"""

import argparse
import json
import math

from flipwalker import protocol
from flipwalker.design.params import PRESETS
from flipwalker.experiments.drive import OFF, carried, hold, run_drive, stack
from flipwalker.experiments.harness import STEP, Conditions, Measured, Run, mean_interval, rate_interval, under
from flipwalker.sim.terrain import Step
from flipwalker.versions import stamped

SURFACES = ("floor", "grass", "rocks", "marble", "snow")
PARTS = ("straight", "transitions", "turns", "backward", "bumps", "slope")
DISTANCE = 2.5  # m, the paper's CoT run (10 BL of Model L)
TIMEOUT = 30.0  # s of body time for 2.5 m: the flat drive on the floor takes 8.7 s
TURNS = ((0.5, 1.0), (1.0, 0.5), (0.0, 1.0), (-1.0, 1.0))  # (left, right) duties; the last is `turn` 1
TURN_S = 4.0  # s of each turn
BUMPS = (0.005, 0.01, 0.015, 0.02)  # m: plank heights
SLOPE = math.radians(10.0)


class Riding:
    """A watch over a stacked drive: ticks in all, ticks the estimate did not read a face up and b face down,
    ticks the truth did not have b carried (it never ends the drive: the caller's own watch may)."""

    def __init__(self):
        self.ticks = self.estimate_off = self.truth_off = 0

    def __call__(self, run):
        face = run.sequencer.estimator.face
        self.ticks += 1
        self.estimate_off += (face["a"], face["b"]) != ("up", "down")
        self.truth_off += not carried(run.twin)
        return None


def _trial():
    """The conditions of a physical trial (the seed draws the robot)."""
    return under(Conditions(spread=True))


def _summary(rows, key="speed_m_per_s"):
    """Success rate (Wilson 95 %) and, over the successes, the mean and 95 % interval of speed and CoT."""
    done = [r for r in rows if r["outcome"] == protocol.DONE]
    out = {"done": len(done), "runs": len(rows), "rate_ci": rate_interval(len(done), len(rows))}
    for k in (key, "speed_bl_per_s", "cost_of_transport"):
        out[k] = mean_interval([r[k] for r in done]) if done else None
    return out


def straight(design, terrain, seeds):
    """2.5 m at duty 1, flat and stacked, per seed; the stacked ones with their Riding counts."""
    rows = {"flat": [], "stacked": []}
    for seed in seeds:
        with _trial():
            flat = run_drive(design, DISTANCE, seed, terrain, timeout=TIMEOUT).as_dict()
            riding = Riding()
            up = run_drive(design, DISTANCE, seed, terrain, timeout=TIMEOUT, stacked=True, watch=riding).as_dict()
        rows["flat"].append(flat)
        rows["stacked"].append({**up, "ticks": riding.ticks, "estimate_off": riding.estimate_off,
                                "truth_off": riding.truth_off, "came_off": up["outcome"] == OFF})
    return {mode: {"summary": _summary(r), "runs": r} for mode, r in rows.items()}


def _phase(run, command):
    """One command to its outcome, settled after: (outcome, s, J, pose, top, lead)."""
    t0, e0 = run.twin.now(), run.twin.power.energy
    outcome = run.command(command, 20.0)
    run.settle()
    c = run.sequencer.config
    return {"outcome": outcome, "seconds": run.twin.now() - t0, "energy_j": run.twin.power.energy - e0,
            "pose": c["pose"], "top": c["top"], "lead": c["lead"]}


def transitions(design, seed):
    """From flat: stack (one flip), then a step back, or forward, off the stack; stack from flat with b
    leading (three flips); and the wheels on top (a on b): duty 1 for 3 s, how far it goes."""
    out = {}
    for off in ("backward", "forward"):
        with _trial():
            run = Run(design, "floor", seed, operator=0.0)
        out["stack"] = _phase(run, {"cmd": "stack"})
        out["unstack_" + off] = _phase(run, {"cmd": "step", "direction": off})
    with _trial():
        run = Run(design, "floor", seed, operator=0.0)
    for _ in range(2):
        _phase(run, STEP)
    out["stack_from_b_leading"] = _phase(run, {"cmd": "stack"})
    with _trial():
        run = Run(design, "floor", seed, operator=0.0)
    for _ in range(3):
        _phase(run, STEP)
    x0, t0 = run.twin.centroid(), run.twin.now()
    hold(run, 1.0, 1.0, lambda: run.twin.now() - t0 >= 3.0, 10.0)
    x1 = run.twin.centroid()
    out["wheels_on_top"] = {"pose": run.sequencer.config["pose"], "top": run.sequencer.config["top"],
                            "moved_m": math.hypot(x1[0] - x0[0], x1[1] - x0[1])}
    return out


def _yaw(twin):
    w, x, y, z = twin.segment_pose("a")[1]
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def turn(design, seed, left, right, stacked):
    """TURN_S s at (left, right): yaw rate rad/s (> 0 left), path speed m/s, radius m, and b's ride."""
    with _trial():
        run = Run(design, "floor", seed, operator=0.0)
    if stacked and stack(run) != protocol.DONE:
        return {"outcome": "failed: stack"}
    twin, riding, track = run.twin, Riding(), []

    def watch(run):
        track.append((twin.centroid(), _yaw(twin)))
        return riding(run) if stacked else None

    t0 = twin.now()
    outcome = hold(run, left, right, lambda: twin.now() - t0 >= TURN_S, TURN_S + 1.0, watch)
    yaw = sum((b[1] - a[1] + math.pi) % (2 * math.pi) - math.pi for a, b in zip(track, track[1:]))
    path = sum(math.hypot(b[0][0] - a[0][0], b[0][1] - a[0][1]) for a, b in zip(track, track[1:]))
    return {"outcome": outcome, "left": left, "right": right, "yaw_rate": yaw / TURN_S, "speed": path / TURN_S,
            "radius_m": path / abs(yaw) if abs(yaw) > 1e-3 else None, "estimate_off": riding.estimate_off,
            "truth_off": riding.truth_off, "ticks": riding.ticks}


def driven(design, seed, terrain, stacked, duty, distance, tilt=0.0):
    """A drive `distance` m along +x (duty < 0: backward, -x) from flat or stacked on `terrain`, gravity
    tilted `tilt` rad (a slope up ahead); a RunResult dict with b's ride."""
    with _trial():
        run = Run(design, terrain, seed, operator=0.0)
    for model in (run.twin.model, run.twin.joint.alt_model):  # the joint's look at the other branch too
        model.opt.gravity[0] = -protocol.GRAVITY * math.sin(tilt)
        model.opt.gravity[2] = -protocol.GRAVITY * math.cos(tilt)
    outcome = stack(run) if stacked else protocol.DONE
    start, riding = Measured(run), Riding()
    sign = 1.0 if duty > 0 else -1.0

    def watch(run):
        return (riding(run) or (OFF if not carried(run.twin) else None)) if stacked else None

    if outcome == protocol.DONE:
        outcome = hold(run, duty, duty, lambda: sign * (run.twin.centroid()[0] - start.x0) >= distance, TIMEOUT,
                       watch, "failed: did not cover %.2f m in %.0f s" % (distance, TIMEOUT))
    r = start.result("drive_stacked" if stacked else "drive", 0, outcome).as_dict()
    if sign < 0:  # backward: the distance, speed and CoT of the way it went
        r.update(distance_m=-r["distance_m"], speed_m_per_s=-r["speed_m_per_s"], speed_bl_per_s=-r["speed_bl_per_s"],
                 cost_of_transport=r["energy_j"] / (design.mass * protocol.GRAVITY * max(1e-6, -r["distance_m"])))
    return {**r, "estimate_off": riding.estimate_off, "truth_off": riding.truth_off}


def measure(args):
    """Every asked part for every asked model: a dict by model, then by part."""
    seeds = list(range(args.seeds))
    out = {}
    for name in args.models:
        design, found = PRESETS[name], {}
        if "straight" in args.parts:
            found["straight"] = {t: straight(design, t, seeds) for t in args.terrains}
        if "transitions" in args.parts:
            found["transitions"] = [transitions(design, s) for s in seeds]
        if "turns" in args.parts:
            found["turns"] = {mode: [[turn(design, s, lt, rt, mode == "stacked") for s in seeds] for lt, rt in TURNS]
                              for mode in ("stacked", "flat")}
        if "backward" in args.parts:
            found["backward"] = {mode: [driven(design, s, "floor", mode == "stacked", -1.0, DISTANCE) for s in seeds]
                                 for mode in ("stacked", "flat")}
        if "bumps" in args.parts:
            found["bumps"] = {mode: {h: [driven(design, s, Step(h, 0.4, 0.3), mode == "stacked", 1.0, 1.2)
                                         for s in seeds] for h in BUMPS} for mode in ("stacked", "flat")}
        if "slope" in args.parts:
            found["slope"] = {mode: [driven(design, s, "floor", mode == "stacked", 1.0, DISTANCE, SLOPE)
                                     for s in seeds] for mode in ("stacked", "flat")}
        out[name] = found
    return out


def _mean(m, fmt="%.2f"):
    """A (mean, low, high) as 'mean (low-high)', or a dash."""
    return "-" if m is None else (fmt + " (" + fmt + "-" + fmt + ")") % tuple(m) if m[2] - m[1] > 1e-9 else fmt % m[0]


def _rate(s):
    return "%d/%d" % (s["done"], s["runs"]) + ("" if s["done"] in (0, s["runs"]) else
                                               " (%.2f-%.2f)" % tuple(s["rate_ci"]))


def report(found):
    """The tables as text."""
    lines = []
    for name, parts in found.items():
        for terrain, modes in parts.get("straight", {}).items():
            for mode, r in modes.items():
                s = r["summary"]
                extra = ""
                if mode == "stacked":
                    runs = r["runs"]
                    extra = "; b came off %d/%d; estimate off %d of %d ticks, truth off %d" % (
                        sum(x["came_off"] for x in runs), len(runs), sum(x["estimate_off"] for x in runs),
                        sum(x["ticks"] for x in runs), sum(x["truth_off"] for x in runs))
                lines.append("%s %-6s %-7s 2.5 m in 30 s %s; m/s %s; BL/s %s; CoT %s%s" % (
                    name, terrain, mode, _rate(s), _mean(s["speed_m_per_s"], "%.3f"),
                    _mean(s["speed_bl_per_s"]), _mean(s["cost_of_transport"]), extra))
        for i, t in enumerate(parts.get("transitions", ())):
            lines.append("%s transitions, seed %d: %s" % (name, i, "; ".join(
                "%s %s %.2f s %.2f J -> %s %s" % (k, v["outcome"], v["seconds"], v["energy_j"], v["pose"],
                                                  v["top"] or v["lead"])
                for k, v in t.items() if k != "wheels_on_top")))
            w = t["wheels_on_top"]
            lines.append("%s wheels on top (%s, %s on top): duty 1 for 3 s moved %.4f m" % (
                name, w["pose"], w["top"], w["moved_m"]))
        for mode, cases in parts.get("turns", {}).items():
            for rows in cases:
                turned = [r for r in rows if "yaw_rate" in r]
                if not turned:
                    lines.append("%s turn %s: %s" % (name, mode, rows[0]["outcome"]))
                    continue
                radii = [r["radius_m"] for r in turned if r["radius_m"] is not None]
                ride = "" if mode == "flat" else "; estimate off %d/%d ticks, truth off %d" % tuple(
                    sum(r[k] for r in turned) for k in ("estimate_off", "ticks", "truth_off"))
                lines.append("%s turn %-7s duties %+.1f/%+.1f: %s rad/s, path %s m/s, radius %s m%s; %s" % (
                    name, mode, turned[0]["left"], turned[0]["right"], _mean(mean_interval(r["yaw_rate"] for r in turned)),
                    _mean(mean_interval(r["speed"] for r in turned), "%.3f"),
                    _mean(mean_interval(radii), "%.3f") if radii else "-", ride,
                    sorted({r["outcome"] for r in rows})))
        for key, label in (("backward", "backward 2.5 m"), ("slope", "10 deg up 2.5 m")):
            for mode, rows in parts.get(key, {}).items():
                s = _summary(rows)
                lines.append("%s %s %-7s %s; m/s %s; CoT %s; truth off %d ticks" % (
                    name, label, mode, _rate(s), _mean(s["speed_m_per_s"], "%.3f"), _mean(s["cost_of_transport"]),
                    sum(r["truth_off"] for r in rows)))
        for mode, heights in parts.get("bumps", {}).items():
            for h, rows in heights.items():
                s = _summary(rows)
                lines.append("%s plank %2.0f mm %-7s over 1.2 m %s; m/s %s; b came off %d; %s" % (
                    name, 1e3 * float(h), mode, _rate(s), _mean(s["speed_m_per_s"], "%.3f"),
                    sum(r["outcome"] == OFF for r in rows), sorted({r["outcome"] for r in rows})))
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="physical trials per case")
    parser.add_argument("--models", nargs="+", default=["L", "S"], choices=sorted(PRESETS))
    parser.add_argument("--terrains", nargs="+", default=list(SURFACES), choices=SURFACES)
    parser.add_argument("--parts", nargs="+", default=list(PARTS), choices=PARTS)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    found = measure(args)
    if args.json:
        print(json.dumps(stamped({"seeds": args.seeds, "found": found})))
        return
    print("driving stacked (b on the wheeled a) beside flat (b dragged), %d physical trials per case" % args.seeds)
    print("\n".join(report(found)))


if __name__ == "__main__":
    main()
