"""Eq. (3)'s climbing flip, set up literally (Fig. 3(a)), and the search for the highest ledge it climbs.

The robot lies on a deck with its trailing segment hanging over the edge down to the floor; the gait's
step from flat makes that segment push the floor and flip up onto the other. h (the paper's climbing
height: the stationary segment's hinge interface centre above the floor) is measured on the settled pose:
the obstacle the robot climbs. The hinge is also measured where eq. (3) states it, as the climbing segment
passes upright (or at its highest, when it does not): a slow push tilts the deck segment back over the
edge, and the hinge then stands about 17 mm (L) / 19 mm (S) lower than at rest (`upright_height_m`).
Nothing in the gait knows about ledges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Record, Run, counted, highest


DECK_INSET = 0.25  # the deck's edge lies this share of the end radius beyond the deck segment's interface centre:
# the leading segment's rounded rear end rests on the deck


@dataclass
class ClimbResult(Record):
    """One climbing flip from a ledge. Heights m, time s."""

    model: str
    segment_length_m: float
    drop_m: float
    climb_height_m: float | None  # h of eq. (3): the stationary segment's hinge interface centre above the
    # floor on the settled pose before the push (None: the robot never came to rest on the ledge)
    upright_height_m: float | None  # the same as the climbing segment passes upright, or at its highest
    hang_deg: float | None  # how far the climbing segment hangs down from the level before its push
    climbed: bool
    outcome: str
    sim_seconds: float


def run_climb(design: Design = MODEL_L, drop: float = 0.05, seed: int = 0, ground: str = "floor",
              frame_hook=None) -> ClimbResult:
    """Eq. (3)'s climbing flip from a ledge `drop` m above the floor; climbed: it ended stacked on top.
    `frame_hook(twin)` sees every gait tick (harness.Run).

    A pose the gait cannot read as lying (the hanging segment beyond the estimator's face-up tilt) or the
    robot pulled off the deck is reported as such, not as a failed climb.
    """
    import numpy as np

    from flipwalker.gait.estimator import UP
    from flipwalker.sim.model import geometry
    from flipwalker.sim.terrain import Ledge

    g = geometry(design)
    edge = -g.e - DECK_INSET * g.end_radius
    run = Run(design, terrain=Ledge(drop, edge, ground), seed=seed, frame_hook=frame_hook)
    twin = run.twin
    t0 = twin.now()
    ida, idb = twin.model.body("a").id, twin.model.body("b").id

    def hinge_height():
        a = twin.data.xmat[ida].reshape(3, 3)
        return float((twin.data.xpos[ida] + a @ np.array([-g.e, 0.0, 0.0]))[2]) + drop

    def lift():
        """How far the climbing segment's axis stands above the horizontal, deg (90: upright over the hinge)."""
        away = -twin.data.xmat[idb].reshape(3, 3)[:, 0]  # from the hinge toward b's far end
        return math.degrees(math.atan2(away[2], -away[0]))

    def result(climbed, outcome, rest=None, upright=None, hang=None):
        return ClimbResult(design.name, design.segment_length, drop, rest, upright, hang, climbed, outcome,
                           twin.now() - t0)

    if not run.settle():
        return result(False, "failed: the robot did not come to rest on the ledge")
    b = twin.data.xmat[idb].reshape(3, 3)
    rest, hang = hinge_height(), math.degrees(math.acos(min(1.0, float(b[2, 2]))))
    if rest < drop:  # below the deck's top: the rear end went over the edge
        return result(False, "failed: the hanging segment pulled the robot off the deck", rest, rest, hang)
    if b[2, 2] < UP:
        return result(False, "failed: the segment hangs %.0f deg, steeper than the gait reads as lying" % hang,
                      rest, rest, hang)
    seen = {"best": -90.0, "h": rest, "upright": None}

    def watch(_twin):
        angle = lift()
        if seen["upright"] is None and angle >= 90.0:
            seen["upright"] = hinge_height()
        if angle > seen["best"]:
            seen["best"], seen["h"] = angle, hinge_height()
        if frame_hook is not None:
            frame_hook(_twin)

    run.hook = watch
    outcome = run.command(STEP, timeout=STEP_TIMEOUT_S)
    upright = seen["upright"] if seen["upright"] is not None else seen["h"]
    return result(outcome == protocol.DONE, outcome, rest, upright, hang)


def measured_climbing_height(design: Design = MODEL_L, seed: int = 0, scan: float = 0.01,
                             resolution: float = 0.0005, progress=None, ground: str = "floor") -> dict:
    """The highest h the twin's climbing flip reaches: harness.highest over ledges from 0 m down, `scan` m
    apart, bisected to `resolution` m. progress(done, None) after each run.

    Returns {"climb_height_m": h of the highest climb, "ledge_m": its ledge's height, "failed_height_m": h of
    the lowest failure above it, "failure": its outcome, "lower_failures": the ledges' drops, m, that failed
    below the highest climb (a window), "scan": [{"drop_m", "climb_height_m", "climbed"}] of every ledge
    tried, lowest first, "runs": [ClimbResult.as_dict(), ...]} (heights None where nothing climbed or nothing
    failed up to the deepest ledge)."""
    from flipwalker.sim.terrain import Ledge

    attempt, runs = counted(lambda drop: run_climb(design, drop, seed, ground), progress)
    found = highest(attempt, 0.0, Ledge.MAX_DROP, scan, resolution)
    best, worst = found.best, found.failed
    return {"model": design.name, "segment_length_m": design.segment_length,
            "climb_height_m": best[1].climb_height_m if best else None,
            "ledge_m": best[1].drop_m if best else None,
            "failed_height_m": worst[1].climb_height_m if worst else None,
            "failure": worst[1].outcome if worst else None,
            "lower_failures": found.below(),
            "scan": sorted(({"drop_m": r.drop_m, "climb_height_m": r.climb_height_m, "climbed": r.climbed}
                            for r in runs), key=lambda row: row["drop_m"]),
            "runs": [r.as_dict() for r in runs]}


SLOW_SERVO = 0.5  # rad/s: a servo this slow gives the segment no kinetic energy to speak of
REACH_DROPS = (-0.006, -0.001, 0.004, 0.009, 0.014)  # m of ledge around eq. (3)'s h (the push lowers the
# hinge by about the 16 mm it stands above the deck at rest, and a few mm more)


def slow_push(design: Design, drop: float, seconds: float = 9.0):
    """Push the hanging segment with a slow servo, legs held at the gait's push angle: (the highest its
    axis gets above the horizontal, deg (90: upright over the hinge), the hinge's height above the floor
    as it came upright, or at its highest if it never did, m)."""
    from flipwalker.gait.settings import settings_for
    from flipwalker.sim import Twin
    from flipwalker.sim.model import geometry
    from flipwalker.sim.terrain import Ledge

    slow = design.with_(name=f"{design.name}, slow servo", servo_no_load_speed=SLOW_SERVO)
    g = geometry(slow)
    twin = Twin(slow, terrain=Ledge(drop, -g.e - DECK_INSET * g.end_radius))
    twin.advance(1.0)  # hang and settle
    twin.set_leg("b", settings_for(slow)["push_angle"])
    a, b, best, hinge, upright = twin.model.body("a").id, twin.model.body("b").id, -90.0, None, None
    for _ in range(int(seconds / 0.02)):
        twin.advance(0.02)
        away = -twin.data.xmat[b].reshape(3, 3)[:, 0]  # from the hinge toward b's far end
        angle = math.degrees(math.atan2(away[2], -away[0]))
        now = float((twin.data.xpos[a] + twin.data.xmat[a].reshape(3, 3) @ [-g.e, 0, 0])[2]) + drop
        if upright is None and angle >= 90.0:
            upright = now
        if angle > best:
            best, hinge = angle, now
    return best, hinge if upright is None else upright


def static_reach(design: Design = MODEL_L, drops=None) -> dict:
    """Eq. (3) as a static reach, measured: slow pushes from ledges around eq. (3)'s h at the gait's push
    angle. Returns {"eq3_m": that h, "upright_m": the highest hinge (as the segment stood upright) of the
    pushes that got it upright, "short_m": the lowest hinge of those that did not, "pushes": [(drop m,
    angle deg, hinge m)]}; None where no push fell on that side."""
    from flipwalker.design.climbing import height
    from flipwalker.gait.settings import settings_for

    eq3 = height(design.servo_offset, design.leg_length, theta=settings_for(design)["push_angle"],
                 interface=design.interface_distance)
    if drops is None:
        drops = [eq3 + x for x in REACH_DROPS]
    pushes = [(drop, *slow_push(design, drop)) for drop in drops]
    upright = [h for _, angle, h in pushes if angle >= 90.0]
    short = [h for _, angle, h in pushes if angle < 90.0]
    return {"eq3_m": eq3, "upright_m": max(upright) if upright else None, "short_m": min(short) if short else None,
            "pushes": pushes}
