"""To the gap's edge by the robot itself, then across (issue 22, docs/paper-errata.md E9, docs/gap-edge.md).

cross_gap crosses the 180 mm gap from 5-30 mm short of the near edge (Model L). This experiment starts the
robot `start` m short (0.3-1.5 m) and lets it get into that window by itself, one of two ways, then runs
cross_gap unchanged (approach 0: it bridges from where the robot stands):

- "odometry": the operator tells the edge's distance once, at the start (a tape). The robot walks the
  whole flip-walking cycles the odometry believes end at most OVER_M past the window's middle
  (gait/odometry.py counts a quarter of the settings' cycle_advance a flip), then drives the rest, ahead
  or back, by the settings' drive_speed at full duty (timed as maneuvers.drive_distance times cross_gap's
  own approach). Below full duty the TT wheels crawl or stick: at duty 0.5 the drawn robots of seeds 0-4
  made 3-40 mm in 1.5 s, at 0.35 under 1 mm, so the slow part is the wheels at full duty, not a low duty.
- "camera": nothing is told. At rest the robot looks (experiments.edge_camera: the edge's image row, the
  pinhole model, a's pitch from its IMU); while the edge is farther than a cycle plus a margin it walks a
  cycle, then hops on the wheels HOP_SHARE of the way to NEAR_M and looks again, until the edge is within
  LOOK_DONE_M. The camera never sees the window (its nearest ground is 37 mm ahead of the front), so the
  last 40-50 mm are dead reckoned from the last look.

The near deck runs RUN_UP m behind the edge (Gap's default 1.2 m does not hold a robot 1.5 m short of it);
the gap itself is Gap's. The measure is the twin's truth at the handover: the front's distance short of
the edge, against the window's middle (the settings' gap_placement).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments import edge_camera
from flipwalker.experiments.gap import MANEUVER_TIMEOUT_S, across, bottom_watch, judged
from flipwalker.experiments.harness import Record, Run
from flipwalker.gait.maneuvers import drive_seconds
from flipwalker.sim.terrain import Gap

WAYS = ("odometry", "camera")
WINDOW = (0.005, 0.030)  # m short of the edge from where cross_gap crosses 180 mm (experiments.gap.placements)
RUN_UP = 2.2  # m of near deck behind the edge
CYCLE_ERROR = 0.05  # the share a walked cycle may go long (docs/goto.md: 2-5 %)
OVER_M = 0.03  # m past the window's middle (10 mm past the edge) the odometry's cycles may believe they end:
# a's centre stays 115 mm behind the edge, and the wheels back the front into the window
CLEAR_M = 0.15  # m a walked cycle must leave the front short of the edge (camera way: from the nearer reading)
NEAR_M = 0.055  # m short of the edge the camera's hops aim at: the edge stays in view (37 mm is the limit)
LOOK_DONE_M = 0.07  # m: a look this near ends the hops; the rest is dead reckoned
HOP_SHARE = 0.7  # of the way to NEAR_M a hop drives (a drawn robot's wheels go up to 10 % long)
LOOKS = 12  # looks before the camera way gives up
REST_S = 0.3  # s the robot rests before it looks...
PITCH_S = 0.2  # ...and the s over which it averages a's pitch
FRAME = (320, 240)  # the served twin's frame size
FLIP_TIMEOUT_S = 20.0  # body time per flip


@dataclass
class GapEdgeResult(Record):
    """One approach and crossing. Distances m (short of the near edge), times s, energies J."""

    model: str
    way: str
    seed: int
    start_m: float  # where the robot's front started, short of the edge
    handover_m: float  # where it stood when cross_gap began (the twin's truth)
    placement_error_m: float  # handover_m less the window's middle (gap_placement): + short, - long
    in_window: float  # 1.0 where handover_m lies in WINDOW
    believed_m: float  # where the robot believed it stood at the handover
    crossed: float  # 1.0 where both segments came to rest on the far platform, the bottom untouched
    looks: int  # camera frames the approach judged by
    approach_s: float
    time_s: float
    energy_j: float
    flips_ok: int
    flips_failed: int
    outcome: str


class Approach:
    """The run, the design's numbers the approach knows (the settings, the camera's mount) and what it did."""

    def __init__(self, run: Run):
        from flipwalker.sim.model import WHEEL_DROP, geometry

        self.run, self.seq, self.twin = run, run.sequencer, run.twin
        self.g, self.drop = geometry(run.design), WHEEL_DROP
        model = run.twin.model
        cam = model.camera(run.twin.prefix + "onboard").id
        self.cam_x, self.cam_z = float(model.cam_pos[cam][0]), float(model.cam_pos[cam][2])
        self.fovy = math.radians(float(model.cam_fovy[cam]))
        self.looks, self.believed = 0, math.nan

    def flips(self, steps: int) -> str:
        return self.run.command({"cmd": "flip_forward", "steps": steps}, FLIP_TIMEOUT_S * steps)

    def drive(self, metres: float) -> str:
        """Drive `metres` (back where negative) at full duty by dead reckoning (drive_speed after the
        spin-up), then rest."""
        if abs(metres) < 0.002:
            return protocol.DONE
        duty = math.copysign(1.0, metres)
        seconds = drive_seconds(self.seq.settings, duty, abs(metres))
        outcome = self.run.command({"cmd": "drive", "left": duty, "right": duty, "duration": seconds}, seconds + 2.0)
        self.run.settle()
        return outcome

    def look(self) -> tuple:
        """(metres from the front to the edge, the same from one row nearer) by the camera, at rest; (None,
        None) where no edge is in view. a's pitch is its accelerometer's, the mean over PITCH_S after REST_S
        (the IMUs read still while a drive's braking still tips a by up to 14 degrees)."""
        run, est = self.run, self.seq.estimator
        run.settle()
        end = self.twin.now() + REST_S
        while self.twin.now() < end:
            run.tick()
        pitches, end = [], self.twin.now() + PITCH_S
        while self.twin.now() < end:
            run.tick()
            pitches.append(est.pitch["a"])
        pitch = sum(pitches) / len(pitches)
        g = self.g
        # the camera's height: a's centre on its wheels (WHEEL_DROP under its bottom), then the mount, pitched
        centre = g.end_radius + self.drop - g.wheel_x * math.sin(pitch)
        height = centre + self.cam_x * math.sin(pitch) + self.cam_z * math.cos(pitch)
        behind = (g.e + g.end_radius - self.cam_x) * math.cos(pitch)  # the camera behind the front
        frame = self.twin.camera_frame(*FRAME)
        self.looks += 1
        row = edge_camera.edge_row(frame, self.fovy, pitch)
        if row is None:
            return None, None
        far, near = (edge_camera.ground_distance(r, frame.shape[0], self.fovy, pitch, height) for r in (row, row + 1))
        if far is None:
            return None, None
        return far - behind, near - behind

    def front_short(self, edge: float) -> float:
        """The twin's truth: metres from a's front to the edge."""
        return edge - (self.twin.segment_pose("a")[0][0] + self.run.design.segment_length / 2)


def by_odometry(ap: Approach, told: float) -> str:
    """The operator's `told` m, once: the whole cycles whose believed end leaves the front at most OVER_M
    past the window's middle, then the rest on the wheels, ahead or back, by the odometry's count of the
    flips (a flip errs 2-5 %, a drive about 10 %: the cycles take as much of the way as they safely can)."""
    seq = ap.seq
    target, cycle = seq.settings["gap_placement"], seq.settings["cycle_advance"]
    cycles = 0
    while told - target - (cycles + 1) * cycle >= -OVER_M:
        cycles += 1
    x0 = seq.odometry.pose()["x"]
    if cycles:
        outcome = ap.flips(4 * cycles)
        if outcome != protocol.DONE:
            return outcome
    outcome = ap.drive(told - target - (seq.odometry.pose()["x"] - x0))
    ap.believed = told - (seq.odometry.pose()["x"] - x0)  # the odometry's own count (a drive's spin-up in it)
    return outcome


def by_camera(ap: Approach) -> str:
    """Look, walk cycles while the edge lies farther than a cycle and CLEAR_M (by the nearer reading), hop
    on the wheels towards NEAR_M while it lies beyond LOOK_DONE_M, then drive the rest to the window's
    middle by dead reckoning."""
    target, cycle = ap.seq.settings["gap_placement"], ap.seq.settings["cycle_advance"]
    last = math.inf
    while ap.looks < LOOKS:
        seen, near = ap.look()
        if seen is None:
            return "failed: no edge in the camera's view"
        if seen > last + 0.05:  # moving on, the edge cannot recede: what is seen now is another edge
            return "failed: lost the edge (seen %.3f m after %.3f m)" % (seen, last)
        last = seen
        if seen <= LOOK_DONE_M:
            outcome = ap.drive(seen - target)
            ap.believed = target if seen - target >= 0.002 else seen
            return outcome
        if near - cycle * (1.0 + CYCLE_ERROR) >= CLEAR_M:
            outcome, last = ap.flips(4), math.inf  # a cycle's advance is too uncertain to check the next look by
        else:
            outcome = ap.drive(HOP_SHARE * (seen - NEAR_M))
        if outcome != protocol.DONE:
            return outcome
    return "failed: the edge not within %.3f m after %d looks" % (LOOK_DONE_M, LOOKS)


def run_gap_edge(design: Design = MODEL_L, start_m: float = 0.6, way: str = "odometry", seed: int = 0,
                 width: float | None = None, frame_hook=None, spread: bool | None = None) -> GapEdgeResult:
    """From `start_m` m short of the near edge of the gap (`width` m, Gap's 180 mm by default) into
    cross_gap's window `way` ("odometry" or "camera"), then cross_gap from there; the twin's truth at the
    handover and whether the robot crossed (the gap's bottom untouched). `spread`: harness.Run's (None: the
    run's conditions; True: the seed draws the robot)."""
    if way not in WAYS:
        raise ValueError("way %r: one of %s" % (way, ", ".join(WAYS)))
    gap = Gap(Gap.width if width is None else width, edge=design.segment_length / 2 + start_m, run_up=RUN_UP)
    run = Run(design, terrain=gap, seed=seed, frame_hook=frame_hook, spread=spread)
    ap, twin = Approach(run), run.twin
    t0, e0 = twin.now(), twin.power.energy
    touched, run.hook = bottom_watch(twin, frame_hook)
    run.settle()
    outcome = by_odometry(ap, start_m) if way == "odometry" else by_camera(ap)
    handover, approach_s = ap.front_short(gap.edge), twin.now() - t0
    if outcome == protocol.DONE and not touched:
        outcome = run.command({"cmd": "cross_gap", "approach": 0.0}, MANEUVER_TIMEOUT_S)
    crossed = across(run, gap) and not touched
    outcome = judged(outcome, crossed, touched, t0)
    target, seq = run.sequencer.settings["gap_placement"], run.sequencer
    return GapEdgeResult(
        model=design.name, way=way, seed=seed, start_m=start_m, handover_m=handover,
        placement_error_m=handover - target, in_window=float(WINDOW[0] <= handover <= WINDOW[1]),
        believed_m=ap.believed, crossed=float(crossed), looks=ap.looks, approach_s=approach_s,
        time_s=twin.now() - t0, energy_j=twin.power.energy - e0, flips_ok=seq.flips_ok,
        flips_failed=seq.flips_failed, outcome=outcome)
