"""Floor 4: the twin's climbing experiments, each searched for the highest it manages.

- `run_climb`: eq. (3)'s climbing flip, set up literally. The robot lies on a deck with its trailing
  segment hanging over the edge down to the floor; the gait's step from flat makes that segment push the
  floor and flip up onto the other. h (the paper's climbing height: the stationary segment's hinge
  interface centre above the floor) is measured on the settled pose: the obstacle the robot climbs. The
  hinge is also measured where eq. (3) states it, as the climbing segment passes upright (or at its
  highest, when it does not): a slow push tilts the deck segment back over the edge, and the hinge then
  stands about 17 mm (L) / 19 mm (S) lower than at rest (`upright_height_m`).
- `run_step`: flip-walking up a step from the floor, the robot's front `approach` m short of its face
  (the operator's choice in the paper's trials: the panel has no approach logic, nor has the gait).

`measured_climbing_height` and `highest_step` raise the ledge or the step until a run fails, then bisect. Both use
the ordinary gait (flipwalker.gait): nothing in it knows about ledges or steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.scenarios import Record, Run

APPROACHES = (0.0, 0.04, 0.08, 0.12)  # m between the robot's front and the step's face, searched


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


@dataclass
class StepResult(Record):
    """One walk up a step. Heights and distances m, time s."""

    model: str
    segment_length_m: float
    height_m: float
    approach_m: float
    climbed: bool  # both segments came to rest on the step's top
    flips_ok: int
    flips_failed: int
    outcome: str
    sim_seconds: float


def _settle(run, timeout=4.0):
    """Tick until both segments lie still; False if `timeout` s of body time pass first."""
    t0, est = run.twin.now(), run.sequencer.estimator
    while not (est.still["a"] and est.still["b"]):
        if run.twin.now() - t0 > timeout:
            return False
        run.tick()
    return True


def run_climb(design: Design = MODEL_L, drop: float = 0.05, seed: int = 0, ground: str = "floor") -> ClimbResult:
    """Eq. (3)'s climbing flip from a ledge `drop` m above the floor; climbed: it ended stacked on top.

    A pose the gait cannot read as lying (the hanging segment beyond the estimator's face-up tilt) or the
    robot pulled off the deck is reported as such, not as a failed climb.
    """
    import numpy as np

    from flipwalker.gait.estimator import UP
    from flipwalker.sim.model import geometry
    from flipwalker.sim.terrain import Ledge

    g = geometry(design)
    edge = -g.e - 0.25 * g.end_radius  # the leading segment's rounded rear end rests on the deck
    run = Run(design, terrain=Ledge(drop, edge, ground), seed=seed)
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

    if not _settle(run):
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

    run.hook = watch
    outcome = run.command({"cmd": "step", "direction": "forward"}, timeout=20.0)
    upright = seen["upright"] if seen["upright"] is not None else seen["h"]
    return result(outcome == protocol.DONE, outcome, rest, upright, hang)


def run_step(design: Design = MODEL_L, height: float = 0.05, approach: float = 0.08, seed: int = 0,
             max_flips: int = 12, ground: str = "floor") -> StepResult:
    """Flip-walk forward at a step `height` m high whose face is `approach` m ahead of the robot, until
    both segments lie on its top (climbed) or a flip fails or `max_flips` flips have been made."""
    from flipwalker.sim.model import geometry
    from flipwalker.sim.terrain import Step

    run = Run(design, terrain=Step(height, design.segment_length / 2 + approach, ground=ground), seed=seed)
    twin, t0 = run.twin, run.twin.now()
    above = height + 0.5 * geometry(design).end_radius  # a segment lying on the top has its centre t/2 up
    outcome, on_top = protocol.DONE, False
    for _ in range(max_flips):
        outcome = run.command({"cmd": "step", "direction": "forward"}, timeout=20.0)
        if outcome != protocol.DONE:
            break
        lying = run.sequencer.estimator.pose == "flat"
        on_top = lying and all(twin.segment_pose(s)[0][2] > above for s in "ab")
        if on_top:
            break
    if outcome == protocol.DONE and not on_top:
        outcome = "failed: not on the step after %d flips" % max_flips
    seq = run.sequencer
    return StepResult(design.name, design.segment_length, height, approach, on_top, seq.flips_ok,
                      seq.flips_failed, outcome, twin.now() - t0)


def _highest(attempt, scan, resolution, limit):
    """Raise x from 0 by `scan` until attempt(x).climbed fails (or x passes `limit`), then bisect to
    `resolution`; returns ((x, result) of the highest success or None, (x, result) of the failure above
    it or None)."""
    best, worst, x = None, None, 0.0
    while x <= limit + 1e-9:
        r = attempt(x)
        if not r.climbed:
            worst = (x, r)
            break
        best, x = (x, r), x + scan
    if best is not None and worst is not None:
        lo, hi = best[0], worst[0]
        while hi - lo > resolution:
            mid = 0.5 * (lo + hi)
            r = attempt(mid)
            if r.climbed:
                lo, best = mid, (mid, r)
            else:
                hi, worst = mid, (mid, r)
    return best, worst


def _counted(run_one, progress):
    """run_one wrapped to keep every result and report progress(done, None) after each."""
    runs = []

    def attempt(*args):
        r = run_one(*args)
        runs.append(r)
        if progress is not None:
            progress(len(runs), None)
        return r

    return attempt, runs


def measured_climbing_height(design: Design = MODEL_L, seed: int = 0, scan: float = 0.01,
                             resolution: float = 0.0005, progress=None, ground: str = "floor") -> dict:
    """The highest h the twin's climbing flip reaches: ledges `scan` m apart up to the first that fails,
    then bisection to `resolution` m. progress(done, None) after each run.

    Returns {"climb_height_m": h of the highest climb, "failed_height_m": h of the lowest failure above it,
    "failure": its outcome, "runs": [ClimbResult.as_dict(), ...]} (heights None where nothing climbed or
    nothing failed up to the deepest ledge).
    """
    from flipwalker.sim.terrain import Ledge

    attempt, runs = _counted(lambda drop: run_climb(design, drop, seed, ground), progress)
    best, worst = _highest(attempt, scan, resolution, Ledge.MAX_DROP)
    return {"model": design.name, "segment_length_m": design.segment_length,
            "climb_height_m": best[1].climb_height_m if best else None,
            "failed_height_m": worst[1].climb_height_m if worst else None,
            "failure": worst[1].outcome if worst else None,
            "runs": [r.as_dict() for r in runs]}


def highest_step(design: Design = MODEL_L, seed: int = 0, approaches=APPROACHES, scan: float = 0.01,
                 resolution: float = 0.001, progress=None, ground: str = "floor") -> dict:
    """The highest step the robot flip-walks onto, from the best of `approaches` (m short of the face):
    for each, steps from `scan` m up `scan` apart until one fails, then bisection to `resolution` m.

    Returns {"height_m", "approach_m", "failed_height_m", "failure" of the best approach (None where no
    step was climbed), "by_approach": {approach: its height or None}, "runs": [StepResult.as_dict()]}.
    """
    from flipwalker.sim.terrain import Step

    attempt, runs = _counted(lambda h, approach: run_step(design, h, approach, seed, ground=ground), progress)
    found = {}
    for approach in approaches:  # heights from `scan` up: a step must have a height
        found[approach] = _highest(lambda x: attempt(scan + x, approach), scan, resolution, Step.MAX_HEIGHT - scan)
    climbed = {a: best[1].height_m for a, (best, _) in found.items() if best is not None}
    top = max(climbed, key=climbed.get) if climbed else None
    worst = found[top][1] if top is not None else None
    return {"model": design.name, "segment_length_m": design.segment_length,
            "height_m": climbed.get(top), "approach_m": top,
            "failed_height_m": worst[1].height_m if worst else None,
            "failure": worst[1].outcome if worst else None,
            "by_approach": {a: climbed.get(a) for a in approaches},
            "runs": [r.as_dict() for r in runs]}
