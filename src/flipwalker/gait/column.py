"""Following in a column (issue 22): robots flip-walk one behind the other and never meet, each deciding
from its own odometry and what the robot ahead radios.

A column's start poses are known (its layout), so each robot's own dead reckoning (gait.odometry, from the
pair's middle where it started) offset by its start is a pose in the column's frame: that is what a robot
radios to the one behind it. A follower takes its next step only while that step leaves the spacing clear
between its front end and the rear end of the robot ahead. The rule is conservative in the pose it reads:
a robot reaches at most one segment length either side of its middle (lying flat; stacked, half that),
a forward step never moves a rear end back, and one step moves the middle a quarter cycle on.
Dead reckoning drifts, so the spacing must cover the two robots' odometry errors (docs/column.md).
MicroPython-safe.
"""

import math

STEP, WAIT, STOP = "step", "wait", "stop"  # what a robot of the column does next


def in_column(origin, pose):
    """An odometry pose (gait.odometry.Odometry.pose) in the column's frame, from the robot's known start
    `origin` (x m, y m, heading rad: where its pair's middle started)."""
    c, s = math.cos(origin[2]), math.sin(origin[2])
    return {"x": origin[0] + c * pose["x"] - s * pose["y"], "y": origin[1] + s * pose["x"] + c * pose["y"],
            "yaw": origin[2] + pose["yaw"]}


class Follower:
    """One robot's column rule: where it started, the line its rear end must cross (column frame, x m), the
    spacing to keep (m), its segment length and its gait settings (cycle_advance)."""

    def __init__(self, origin, goal, spacing, length, settings):
        self.origin, self.goal, self.spacing, self.length = origin, goal, spacing, length
        self.advance = settings["cycle_advance"] / 4.0  # one step of the cycle

    def message(self, pose, state):
        """What this robot radios: its pose in the column's frame and its state (STEP, WAIT, STOP or why
        it failed)."""
        here = in_column(self.origin, pose)
        here["state"] = state
        return here

    def room(self, pose, ahead):
        """m between this robot's front end after one more step and the rear end of the robot ahead (its
        radioed message), by the poses alone."""
        here = in_column(self.origin, pose)
        return ahead["x"] - here["x"] - 2.0 * self.length - self.advance

    def next(self, pose, ahead=None):
        """STOP once the believed rear end is past the goal; else STEP where no robot leads (`ahead` None)
        or the step leaves the spacing clear; else WAIT."""
        if in_column(self.origin, pose)["x"] - self.length >= self.goal:
            return STOP
        if ahead is None or self.room(pose, ahead) >= self.spacing:
            return STEP
        return WAIT
