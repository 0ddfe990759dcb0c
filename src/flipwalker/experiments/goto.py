"""goto in the twin: the robot goes to a point by its own odometry (gait/goto.py), and the twin's truth says
how near it ended. The goal and the truth are in the frame the robot started in: x along segment a's
heading, y to its left, from the pair's middle (where gait/odometry.py puts its origin)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import Record, Run
from flipwalker.recording.channels import in_odom, odom_origin

GOAL_M = 0.15  # issue 22: goto ends within this of the goal
TIMEOUT_S = 60.0  # body time goto may take, plus PER_M_S for each metre to the goal
PER_M_S = 30.0
WAY = protocol.COMMANDS["goto"]["way"][3]  # the command's default


@dataclass
class GotoResult(Record):
    """One goto: the goal, where the twin's truth and the odometry each put the robot at the end, and what it
    took. Distances m, times s, energies J."""

    model: str
    terrain: str
    seed: int
    way: str
    goal_x_m: float
    goal_y_m: float
    final_error_m: float  # the truth's distance from the goal: the measure
    arrived: float  # 1.0 where final_error_m <= GOAL_M
    true_x_m: float
    true_y_m: float
    odometry_x_m: float  # the odometry's belief
    odometry_y_m: float
    believed_error_m: float  # the belief's distance from the goal
    odometry_error_m: float  # the belief's distance from the truth
    time_s: float
    energy_j: float
    flips_ok: int
    flips_failed: int
    phases: int  # the maneuver's timeline (stack, turn, walk, drive, ...)
    outcome: str


class StartFrame:
    """The twin's truth in the frame the robot started in (recording.channels' odometry frame: the pair's
    middle, x along a's heading then)."""

    def __init__(self, twin):
        self.twin = twin
        self.origin = odom_origin(self._poses())

    def _poses(self):
        return {s: self.twin.segment_pose(s) for s in ("a", "b")}

    def position(self):
        """(x, y) m now."""
        return in_odom(self.origin, self._poses())


def run_goto(design: Design = MODEL_L, x: float = 2.0, y: float = 1.0, seed: int = 0, terrain: str = "floor",
             way: str = WAY, frame_hook=None, recorder=None) -> GotoResult:
    """The goto command to (`x`, `y`) m, and how near the twin's truth ended to it."""
    run = Run(design, terrain, seed, frame_hook, recorder=recorder, operator=0.0)
    truth, twin, seq = StartFrame(run.twin), run.twin, run.sequencer
    t0, e0 = twin.now(), twin.power.energy
    outcome = run.command({"cmd": "goto", "x": x, "y": y, "way": way}, TIMEOUT_S + PER_M_S * math.hypot(x, y))
    (tx, ty), odo = truth.position(), seq.odometry.pose()
    error = math.hypot(tx - x, ty - y)
    return GotoResult(
        model=design.name, terrain=str(twin.terrain), seed=seed, way=way, goal_x_m=x, goal_y_m=y,
        final_error_m=error, arrived=float(error <= GOAL_M), true_x_m=tx, true_y_m=ty,
        odometry_x_m=odo["x"], odometry_y_m=odo["y"], believed_error_m=math.hypot(odo["x"] - x, odo["y"] - y),
        odometry_error_m=math.hypot(odo["x"] - tx, odo["y"] - ty), time_s=twin.now() - t0,
        energy_j=twin.power.energy - e0, flips_ok=seq.flips_ok, flips_failed=seq.flips_failed,
        phases=len(seq.timeline.phases) if seq.timeline is not None else 0, outcome=outcome)
