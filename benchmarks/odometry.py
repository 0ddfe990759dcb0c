"""The odometry (gait/odometry.py) against the twin's truth over a course with turns: the position error at
the end as a share of the distance the robot truly covered, and the heading error.

The course is how the robot would go there: on the floor it drives (2.7 m a leg, in 1.5 s commands),
turns on the spot and flip-walks a cycle, three times; on grass and river rocks, where the wheels do not
carry it (`travel` flips there), it flip-walks five cycles a leg and turns, four times. The truth is the
pair's middle (both segments' centroid) and segment a's heading, in the frame the robot started in; the
distance is the truth's path, summed between commands.

    .venv/bin/python benchmarks/odometry.py [--terrains floor,grass,rocks] [--seeds 2] [--models L] [--json]
"""

import argparse
import json
import math
import statistics


from flipwalker.experiments.goto import StartFrame
from flipwalker.versions import stamped

GOAL = {"floor": 0.05, "grass": 0.10, "rocks": 0.10}  # issue 22: error over distance
DRIVE = {"cmd": "drive", "left": 1.0, "right": 1.0, "duration": 1.5}


def course(terrain):
    """The commands, in legs: (command, timeout s) each."""
    def turn(speed):
        return ({"cmd": "turn", "speed": speed, "duration": 2.0}, 10.0)

    if terrain == "floor":
        leg = [(DRIVE, 5.0)] * 6 + [turn(1.0)] * 2 + [({"cmd": "flip_forward", "steps": 4}, 60.0)]
        return [leg, leg[:6] + [turn(-1.0)] * 2 + leg[8:], leg]
    leg = [({"cmd": "flip_forward", "steps": 20}, 240.0), turn(1.0), turn(1.0)]
    return [leg, leg[:1] + [turn(-1.0)] * 2, leg, leg[:1]]


class Truth(StartFrame):
    """The twin's pose in the frame the robot started in (goto's StartFrame, the odometry's frame): (x, y,
    yaw), the yaw segment a's heading, unwrapped between readings."""

    def __init__(self, twin):
        StartFrame.__init__(self, twin)
        self.a = twin.model.body("a").id
        self.turned, self._was = 0.0, self._heading()

    def _heading(self):
        m = self.twin.data.xmat[self.a]
        return math.atan2(float(m[3]), float(m[0]))

    def read(self):
        now = self._heading()
        self.turned += math.atan2(math.sin(now - self._was), math.cos(now - self._was))
        self._was = now
        x, y = self.position()
        return float(x), float(y), self.turned


def trial(design, terrain, seed) -> dict:
    from flipwalker import experiments

    run = experiments.Run(design, terrain, seed)
    run.settle()
    truth, odometry = Truth(run.twin), run.sequencer.odometry
    path, last, outcomes = 0.0, truth.read(), []
    for leg in course(terrain):
        for command, timeout in leg:
            outcomes.append(run.command(command, timeout))
            run.settle()
            if command["cmd"] == "turn":  # the yaw, unwrapped, needs readings closer than half a turn
                truth.read()
            now = truth.read()
            path += math.hypot(now[0] - last[0], now[1] - last[1])
            last = now
    x, y, turned = last
    o = odometry
    error = math.hypot(o.x - x, o.y - y)
    return {"terrain": terrain, "model": design.name, "seed": seed, "distance_m": round(path, 3),
            "true_xy_m": [round(x, 3), round(y, 3)], "odometry_xy_m": [round(o.x, 3), round(o.y, 3)],
            "error_m": round(error, 3), "error_share": round(error / path, 4) if path > 0 else None,
            "heading_error_deg": round(math.degrees(o.yaw - turned), 2), "turned_deg": round(math.degrees(turned), 1),
            "flips_ok": run.sequencer.flips_ok, "failed": [out for out in outcomes if out != "done"]}


def main():
    from flipwalker.design.params import PRESETS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrains", default="floor,grass,rocks")
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--models", default="L")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    models = PRESETS
    runs = [trial(models[m], t, seed) for m in args.models.split(",") for t in args.terrains.split(",")
            for seed in range(args.seeds)]
    if args.json:
        print(json.dumps(stamped({"runs": runs, "goal": GOAL})))
        return
    print("odometry against the twin's truth (error at the end / distance covered; goal in brackets)")
    for r in runs:
        goal = GOAL.get(r["terrain"])
        print("  %s %-6s seed %d: %.2f m, turned %.0f deg, error %.3f m = %.1f %% (%s), heading %+.1f deg%s" % (
            r["model"], r["terrain"], r["seed"], r["distance_m"], r["turned_deg"], r["error_m"],
            100 * (r["error_share"] or 0), "-" if goal is None else "%.0f %%" % (100 * goal),
            r["heading_error_deg"], "; not done: " + "; ".join(r["failed"]) if r["failed"] else ""))
    worst = {t: max(r["error_share"] or 0 for r in runs if r["terrain"] == t) for t in {r["terrain"] for r in runs}}
    print("worst error share per terrain: " + ", ".join(
        "%s %.1f %%" % (t, 100 * worst[t]) for t in sorted(worst)) + "; median heading error %.1f deg" % (
        statistics.median(abs(r["heading_error_deg"]) for r in runs)))


if __name__ == "__main__":
    main()
