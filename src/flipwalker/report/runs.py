"""The report's figure runs: each experiment run by its own function (flipwalker.experiments) with a hook that
samples both segments' poses and the energy at every gait tick (Trace), then run again on the same seed, bit
for bit the same, with a hook that renders the chase camera at chosen times (KeyFrames).

Two passes because the times worth a frame (a maneuver's phase boundaries, the run's end) are known only
once the run is over, and a frame costs about 0.1 s of software GL against about 0.2 s for a whole run.
"""

from __future__ import annotations

import time

from flipwalker.gait import GAIT_DT

FRAME = (320, 240)  # px, a key frame
FRAMES = {False: 6, True: 3}  # key frames per run at most: the full report, --quick
DISTANCE = {False: 2.5, True: 0.5}  # m of floor a walk or a drive covers (the report's)
LINE = {False: 2.0, True: 0.5}  # m to the line on the grass (experiments.terrain.LINE_M)
LEDGE = 0.05  # m, the ledge the climbing flip starts from (Model L climbs it)
STEP = 0.05  # m, the step climb_step climbs


class Trace:
    """A frame_hook that keeps every gait tick of a run: the time s since the run's first tick began (the clock
    a maneuver's phases and the two-robot planner's keep: the hook sees a tick after its step), and for each
    robot (one for a Twin, each of a World's) its segments' x and z, m, and its energy drawn, J."""

    def __init__(self):
        self.t, self.robots, self.start = [], [], None

    def __call__(self, body):
        robots = getattr(body, "robots", [body])
        if not self.robots:
            self.robots = [{"ax": [], "az": [], "bx": [], "bz": [], "energy": []} for _ in robots]
            self.start = body.now() - GAIT_DT
        self.t.append(body.now() - self.start)
        for robot, kept in zip(robots, self.robots):
            for s in "ab":
                (x, _, z), _ = robot.segment_pose(s)
                kept[s + "x"].append(x)
                kept[s + "z"].append(z)
            kept["energy"].append(robot.power.energy)


class KeyFrames(Trace):
    """A Trace that also renders the chase camera (sim.views.ChaseCamera, FRAME px) at the first tick at or
    after each of `times` s, following robot `follow` of a World (a Twin: itself); .frames: [(the time asked
    for s, image)], each taken less than a tick later."""

    def __init__(self, times, follow: int = 0):
        super().__init__()
        self.times, self.follow, self.frames, self.camera = sorted(times), follow, [], None

    def __call__(self, body):
        super().__call__(body)
        now = self.t[-1]
        if len(self.frames) >= len(self.times) or now < self.times[len(self.frames)] - 1e-6:
            return
        if self.camera is None:
            from flipwalker.sim.views import ChaseCamera

            twin = body.robots[self.follow] if hasattr(body, "robots") else body
            self.camera = ChaseCamera(twin, *FRAME)
        image = self.camera.frame().copy()
        while len(self.frames) < len(self.times) and now >= self.times[len(self.frames)] - 1e-6:
            self.frames.append((self.times[len(self.frames)], image))

    def close(self):
        if self.camera is not None:
            self.camera.close()


def experiments(design, quick: bool, seed: int = 0) -> list:
    """The figures' runs: [(key, title, the call in words, run(hook) -> result, the robot the camera follows)]."""
    from flipwalker import experiments as ex
    from flipwalker.experiments.coop import run_coop
    from flipwalker.experiments.step import random_approach

    distance, line, approach = DISTANCE[quick], LINE[quick], random_approach(seed)
    name = design.name
    return [
        ("walk", f"Model {name} flip-walks {distance:g} m on the floor",
         f"run_flip(distance={distance:g}, seed={seed})",
         lambda hook: ex.run_flip(design, seed=seed, distance=distance, frame_hook=hook), 0),
        ("drive", f"Model {name} drives {distance:g} m on the floor", f"run_drive(distance={distance:g}, seed={seed})",
         lambda hook: ex.run_drive(design, distance, seed, frame_hook=hook), 0),
        ("climb", f"Model {name}: eq. (3)'s climbing flip from a {1e3 * LEDGE:g} mm ledge",
         f"run_climb(drop={LEDGE:g}, seed={seed})", lambda hook: ex.run_climb(design, LEDGE, seed, frame_hook=hook), 0),
        ("step", f"Model {name}: climb_step up a {1e3 * STEP:g} mm step from {1e3 * approach:.0f} mm short",
         f"run_step(height={STEP:g}, approach={approach:.3f}, seed={seed}, maneuver=True)",
         lambda hook: ex.run_step(design, STEP, approach, seed, maneuver=True, frame_hook=hook), 0),
        ("gap", f"Model {name}: cross_gap over the paper's 180 mm gap", f"run_gap(seed={seed})",
         lambda hook: ex.run_gap(design, seed=seed, frame_hook=hook), 0),
        ("grass", f"Model {name} flip-walks on grass to a line {line:g} m ahead",
         f"run_terrain('grass', 'flip', seed={seed}, distance={line:g})",
         lambda hook: ex.run_terrain(design, "grass", "flip", seed, frame_hook=hook, distance=line), 0),
        ("grass-drive", f"Model {name} drives on grass to a line {line:g} m ahead",
         f"run_terrain('grass', 'drive', seed={seed}, distance={line:g})",
         lambda hook: ex.run_terrain(design, "grass", "drive", seed, frame_hook=hook, distance=line), 0),
        ("coop", f"two Model {name} robots climb the paper's 80 mm stage (camera on the climber)",
         f"coop.run_coop('stage', seed={seed})", lambda hook: run_coop(design, "stage", seed=seed, hook=hook), 1),
    ]


def phases(result) -> list:
    """A result's phases as [(name, start s, end s)] ([] for a run without any): a maneuver's timeline, or
    the two-robot planner's (named by robot)."""
    out = []
    for phase in getattr(result, "phases", []) or []:
        if len(phase) == 5:  # coop: [robot, name, start, end, outcome]
            robot, name, start, end, _ = phase
            out.append((f"{('assistant', 'climber')[robot]}: {name}", start, end))
        else:
            name, start, end, _ = phase
            out.append((name, start, end))
    return out


def frame_times(trace: Trace, found: list, most: int) -> list:
    """When to take key frames: the phase boundaries and the end where the run has phases, else evenly over
    the run; at most `most`, spread evenly over the candidates."""
    start, end = trace.t[0], trace.t[-1]
    candidates = sorted({round(p[1], 2) for p in found} | {end}) if found else \
        [start + (end - start) * i / (most - 1) for i in range(most)]
    if len(candidates) <= most:
        return candidates
    return [candidates[round(i * (len(candidates) - 1) / (most - 1))] for i in range(most)]


def traced(run, follow: int, most: int) -> dict:
    """One experiment's two passes: {"result", "trace": Trace, "phases", "frames": [(t s, image)], "seconds"}."""
    t0 = time.perf_counter()
    trace = Trace()
    result = run(trace)
    found = phases(result)
    shots = KeyFrames(frame_times(trace, found, most), follow)
    try:
        again = run(shots)
    finally:
        shots.close()
    if (shots.t, shots.robots) != (trace.t, trace.robots):  # the camera only looks: the same run, tick for tick
        raise RuntimeError("the second pass of a seeded run came out differently (%s, then %s)"
                           % (result.outcome, again.outcome))
    return {"result": result, "trace": trace, "phases": found, "frames": shots.frames,
            "seconds": time.perf_counter() - t0}
