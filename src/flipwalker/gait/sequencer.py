"""The flip-walking gait: the 4-step cycle forward and backward, single steps, legs, driving and turning.

Every motion is a small state machine (a generator) that advances on what the body senses through the
estimator - landed, stacked, fell back - never on fixed delays. The cycle (paper Fig. 2), seen from the
robot lying flat with segment "a" in front:

  step 1: the trailing segment's legs push the ground; it flips onto the leading one (stacked).
  step 2: the stationary (bottom) segment's legs swing up under the top one and lift it past the
          vertical about the far end pair; it lands in front (flat, roles swapped).
  steps 3, 4: the same with the segments' roles exchanged.

The legs fold inside their segment (Table 1's length is one segment), so each flip moves the flipped
segment by one segment length and a cycle advances about 2 segment lengths (docs/paper-errata.md E8).
Backward from flat the leading segment's legs meet the floor just ahead of its rear hinge, and that push
vaults the pair forward over its front end instead: the sequencer refuses backward flips from flat
(`refusal`), and a backward step is possible only off the stack.

A flip that falls back is retried (setting "retries") and then reported as "failed: <reason>".
MicroPython-safe: only math and the gait/protocol modules.
"""

import math

from flipwalker import protocol
from flipwalker.gait import goto, maneuvers
from flipwalker.gait.estimator import Estimator, other
from flipwalker.gait.odometry import Odometry
from flipwalker.gait.settings import DEFAULTS
from flipwalker.gait.sweep import Sweep

CYCLE_STEP = {("flat", "a"): 1, ("stacked", "b"): 2, ("flat", "b"): 3, ("stacked", "a"): 4}
MANEUVERS = dict(maneuvers.MANEUVERS, goto=goto.goto)  # every maneuver the sequencer runs, by command name


class Sequencer:
    """Runs one motion at a time on a gait.body.Body; see module docstring and docs/architecture.md."""

    def __init__(self, body, settings=None):
        self.body = body
        self.settings = dict(DEFAULTS)
        if settings:
            self.settings.update(settings)
        self.estimator = Estimator(body)
        self.legs = Sweep(body, self.settings["leg_rate"])  # every leg command goes through it
        self.odometry = Odometry(self.estimator, self.settings)
        self._task = None
        self._phase = "idle"
        self.flips_ok = 0
        self.flips_failed = 0
        self.timeline = None  # the running (or last) maneuver's phases: maneuvers.Timeline
        self.stopping = None  # why the running maneuver must end after its current part, or None

    # -- the contract -------------------------------------------------------------------------------

    @property
    def busy(self):
        return self._task is not None

    @property
    def phase(self):
        return self._phase

    @property
    def config(self):
        return self.estimator.config()

    def refusal(self, command):
        """Why `command` cannot work from the robot's present pose (a sentence), or None.

        Backward from flat is impossible with one servo per segment (module docstring): only a backward
        step off the stack is, and after it the robot lies flat.
        """
        name, pose = command["cmd"], self.estimator.pose
        backward = name == "flip_backward" or (name == "step" and command["direction"] == "backward")
        if not backward:
            return None
        if pose == "flat":
            return ("cannot flip backward from flat: the leading segment's legs would vault the pair forward "
                    "over its front end; flip forward, or step backward from the stacked pose")
        if pose == "stacked" and name == "flip_backward" and command["steps"] > 1:
            return ("only one backward step, off the stack, is possible: it leaves the robot flat, from "
                    "where it cannot flip backward; send steps=1")
        return None

    def start(self, command):
        """Begin a validated motion or drive command (see protocol.COMMANDS); replaces a running drive.
        ValueError (with the reason) for a command the present pose rules out (see refusal)."""
        reason = self.refusal(command)
        if reason:
            raise ValueError(reason)
        name = command["cmd"]
        self.stopping = None
        if name in ("drive", "turn"):
            left, right = ((command["left"], command["right"]) if name == "drive" else
                           (-command["speed"], command["speed"]))
            self._phase = "driving %.2f %.2f" % (left, right)
            self.wheels(left, right)  # now: a drive replaces the one running at once, not a tick on
            task = _task(self.drive(left, right, command["duration"], at_once=True))
        elif name in ("flip_forward", "flip_backward"):
            task = _task(self.flips(name == "flip_forward", command["steps"]))
        elif name == "step":
            task = _task(self.flips(command["direction"] == "forward", 1))
        elif name == "stack":
            task = _task(self.stack())
        elif name == "leg":
            task = self._leg(command["segment"], math.radians(command["angle"]))
        elif name in MANEUVERS:
            self.timeline = maneuvers.Timeline(self)
            task = MANEUVERS[name](self, command)
        else:
            raise ValueError("the sequencer does not run %r" % (name,))
        self._task = task

    def tick(self):
        """Advance the running motion; returns protocol.DONE or 'failed: ...' once when it ends."""
        self.estimator.update()
        self.odometry.update()
        outcome = self._advance()
        self.legs.step()  # after the motion, so a leg it commands this tick moves this tick
        return outcome

    def _advance(self):
        if self._task is None:
            return None
        try:
            outcome = next(self._task)
        except StopIteration:
            outcome = protocol.DONE
        if outcome is not None:
            self._task = None
            self._phase = "idle"
        return outcome

    def label(self, text):
        """Name what the robot is doing now (a maneuver's phase): `phase` shows it."""
        self._phase = text

    def wind_down(self, why):
        """End the running flips or maneuver after the part in progress: a flip lands first, a drive stops
        now; its outcome is then 'stopped ...'."""
        self.stopping = why

    def halt(self, why="halted"):
        """Stop now: wheels off, legs hold where they are, the motion is dropped without an outcome (a
        maneuver's phase in progress is recorded as cut short, `why`)."""
        if self._task is not None and self.timeline is not None:
            self.timeline.cut(why)
        self.wheels(0.0, 0.0)
        limit = self.settings["leg_limit"]
        for s in ("a", "b"):
            angle = self.body.leg_angle(s)
            self.legs.hold(s, max(-limit, min(limit, angle)))
        self._task = None
        self._phase = "idle"

    # -- motions (generators: yield None while running, then the outcome) ---------------------------
    # The steps inside a motion are generators too: they yield None per tick and `return` their result,
    # so `x = yield from step` waits for it and carries on in the same tick.

    def drive(self, left, right, seconds, sensed=None, at_once=False):
        """Wheel duties `left`, `right` for `seconds` s, or until `sensed()` is true; a generator returning
        protocol.DONE (the time ran out), "sensed" or "stopped" (wound down). The wheels stop either way.
        A motion's drive lets a leg still sweeping (gait.sweep) get where it is going first: a leg swinging
        home may scrape the ground, and `sensed` may read the cell current (gait.wheels), which must not hold
        a servo's. `at_once`: the operator's drive command, whose wheels turn as it arrives."""
        body = self.body
        if not at_once:
            yield from self.legs_home()
        self.wheels(left, right)
        end = body.now() + seconds
        outcome = protocol.DONE
        while body.now() < end - 1e-9:
            if self.stopping:
                outcome = "stopped"
                break
            if sensed is not None and sensed():
                outcome = "sensed"
                break
            yield None
        self.wheels(0.0, 0.0)
        return outcome

    def legs_home(self):
        """Wait until no leg is sweeping (gait.sweep) or the motion winds down; a generator that returns at once
        where none is (the datasheet robot's legs never sweep)."""
        while self.legs.sweeping() and not self.stopping:
            yield None

    def wheels(self, left, right):
        """Set the wheel duties (checked by the body), and tell the odometry."""
        self.body.set_wheels(left, right)
        self.odometry.wheels(left, right)

    def _leg(self, segment, angle):
        self.legs.set(segment, angle)
        self._phase = "leg %s to %.0f deg" % (segment, math.degrees(angle))
        return self._leg_wait(segment, angle)

    def _leg_wait(self, segment, angle):
        tol = self.settings["leg_tolerance"] / 2.0
        last, since = self.body.leg_angle(segment), self.body.now()
        while True:
            now, measured = self.body.now(), self.body.leg_angle(segment)
            if abs(measured - angle) < tol:
                yield protocol.DONE
                return
            if abs(measured - last) > math.radians(0.5):
                last, since = measured, now
            elif now - since > 0.5:
                yield "failed: leg %s stalled at %.1f deg (target %.1f deg)" % (
                    segment, math.degrees(measured), math.degrees(angle))
                return
            yield None

    def fold(self, segment):
        """Fold `segment`'s legs and wait for them, for a maneuver: a generator."""
        return self._fold(segment)

    def flips(self, forward, steps):
        """`steps` flips one after another (each with its retries); a generator returning protocol.DONE, the
        first that did not succeed ('failed: ...'), or 'stopped after flip i/steps' once wound down."""
        for i in range(steps):
            if self.stopping:
                return "stopped after flip %d/%d" % (i, steps)
            outcome = yield from self._flip(forward, i + 1, steps)
            if outcome != protocol.DONE:
                return outcome
        return protocol.DONE

    def stack(self):
        """Flip forward (0-3 flips) until b lies upside down on a, whose wheels then carry it (the cycle's step 2
        pose: docs/stacked-driving.md); a generator like flips."""
        if not (yield from self._wait_settled(self.settings["flip_timeout"])):
            return "failed: the robot did not come to rest flat or stacked"
        est = self.estimator
        at = CYCLE_STEP[(est.pose, est.lead if est.pose == "flat" else est.top)]
        return (yield from self.flips(True, (CYCLE_STEP[("stacked", "b")] - at) % 4))

    def _wait_settled(self, timeout):
        """Wait until the estimator sees the robot flat or stacked; returns False if `timeout` s pass first."""
        end = self.body.now() + timeout
        while self.estimator.pose not in ("flat", "stacked"):
            if self.body.now() > end:
                return False
            yield None
        return True

    def _fold(self, segment):
        """Fold `segment`'s legs to rest and wait until they are there (or retract_timeout has passed)."""
        g = self.settings
        rest = g["rest_angle"]
        self.legs.set(segment, rest)
        end = self.body.now() + g["retract_timeout"]
        while abs(self.body.leg_angle(segment) - rest) > g["leg_tolerance"] and self.body.now() < end:
            yield None

    def _flip(self, forward, number, steps):
        """One flip: from flat (ground push) or from stacked (pry), with retries on falling back; returns
        protocol.DONE or 'failed: ...'."""
        g = self.settings
        if not (yield from self._wait_settled(g["flip_timeout"])):
            return "failed: the robot did not come to rest flat or stacked"
        est = self.estimator
        start_pose = est.pose
        if start_pose == "flat":
            flipper = other(est.lead) if forward else est.lead
            pusher, target, goal = flipper, g["push_angle"], "stacked"
            what = "%s pushes off the ground" % flipper
        else:
            flipper = est.top
            pusher, target, goal = other(flipper), g["pry_angle"], "flat"
            what = "%s lifts %s off the stack" % (other(flipper), flipper)
            if not forward:  # its own legs, swung toward the bottom one, turn it back over the near pair
                pusher, what = flipper, "%s pushes off %s, back" % (flipper, other(flipper))
        key = (start_pose, est.lead if start_pose == "flat" else est.top)
        label = "step %d/4: %s" % (CYCLE_STEP.get(key, 0), what)
        if steps > 1:
            label = "flip %d/%d, %s" % (number, steps, label)
        for attempt in range(1 + int(g["retries"])):
            self._phase = label if attempt == 0 else label + " (retry %d)" % attempt
            if pusher == other(flipper) and start_pose == "stacked":  # the top's legs fold first, not to catch
                yield from self._fold(flipper)
            self.legs.set(pusher, target)
            result = yield from self._watch(start_pose, goal, flipper, pusher, target, forward)
            if result == "ok" or self._at_goal(goal, flipper, forward):  # (or over as it should, only late)
                self.flips_ok += 1
                self.odometry.flipped(forward)
                if goal == "stacked":
                    yield from self._fold(flipper)
                return protocol.DONE
            self.flips_failed += 1
            if est.pose == goal:  # it went over, the wrong way: nothing to retry
                self.legs.set(pusher, g["rest_angle"])
                return "failed: " + result
            self._phase = label + ": %s, folding legs" % result
            yield from self._fold(pusher)
            settled = yield from self._wait_settled(g["flip_timeout"])
            if settled and self._at_goal(goal, flipper, forward):  # it went over after all, once the legs folded
                self.flips_failed -= 1
                self.flips_ok += 1
                self.odometry.flipped(forward)
                return protocol.DONE
            propped = not settled and est.still["a"] and est.still["b"]  # at rest on an edge (a stone)
            if propped and attempt < int(g["retries"]):
                continue  # push once more from there
            if not settled or est.pose != start_pose:
                return "failed: flip failed (%s) and the robot did not settle back" % result
        return "failed: flip failed: %s after %d tries" % (result, 1 + int(g["retries"]))

    def _at_goal(self, goal, flipper, forward):
        """Whether the flip has ended as it should, checked, not assumed: stacked with `flipper` on top,
        turned over the right way, or flat with the segment in front that the direction puts there."""
        est = self.estimator
        if est.pose != goal:
            return False
        if goal == "flat":
            return est.lead == (flipper if forward else other(flipper))
        return est.top == flipper and est.turned_forward(flipper) == forward

    def _landed_quiet(self, pusher):
        """Automatic flip timing: the IMUs read quiet for `landed_quiet` s (None: off), the pusher's legs folded."""
        g, quiet = self.settings, self.settings["landed_quiet"]
        folded = abs(self.body.leg_angle(pusher) - g["rest_angle"]) < g["leg_tolerance"]
        return quiet is not None and folded and self.estimator.quiet_for() >= quiet

    def _wrong_way(self, goal, flipper, forward):
        """How a flip that ended in its goal pose went wrong."""
        if goal == "flat":
            where = ("behind", "in front") if forward else ("in front", "behind")
            return "segment %s landed %s, not %s" % (flipper, where[0], where[1])
        if self.estimator.top != flipper:
            return "segment %s ended on top, not %s" % (other(flipper), flipper)
        way = ("backward", "forward") if forward else ("forward", "backward")
        return "segment %s turned over %s, not %s" % (flipper, way[0], way[1])

    def _watch(self, start_pose, goal, flipper, pusher, target, forward):
        """Follow one flip attempt; returns 'ok' or the reason it failed."""
        g = self.settings
        est = self.estimator
        t0 = self.body.now()
        hold = g["settle_time"]
        left_start = folded = False
        at_goal = back = stalled = stuck = resting = wrong = None  # since when each condition has held
        last_leg, last_t = self.body.leg_angle(pusher), t0
        while True:
            now = self.body.now()
            left_start = left_start or est.pose != start_pose
            leg = self.body.leg_angle(pusher)
            at_limit = abs(leg - target) < g["leg_tolerance"]
            leg_still = at_limit or abs(leg - last_leg) <= g["stall_rate"] * (now - last_t)
            last_leg, last_t = leg, now
            turning = est.pose == "flipping"
            stalled = _since(leg_still and turning and est.turning_rate(flipper) < g["stall_rate"],
                             stalled, now)
            stuck = _since(leg_still and not at_limit and not left_start, stuck, now)  # pushing, nothing moves
            progress = est.progress(flipper)
            if not folded and turning and ((progress > g["fold_at"] and (at_limit or progress > g["coast_at"]))
                                           or (stalled is not None and now - stalled > hold)):
                # past the vertical the flip needs no more push, and legs that have stopped (at their
                # limit or stalled) under a segment that has stopped turning cannot push it further:
                # fold them, so the pusher sits down and gravity decides (landed or fell back)
                folded = True
                self.legs.set(pusher, g["rest_angle"])
            at_goal = _since(self._at_goal(goal, flipper, forward), at_goal, now)
            back = _since(est.pose == start_pose and (left_start or folded or at_limit), back, now)
            resting = _since(folded and turning and est.still["a"] and est.still["b"], resting, now)
            if at_goal is not None and (now - at_goal >= hold or self._landed_quiet(pusher)):
                return "ok"
            wrong = _since(est.pose == goal and at_goal is None, wrong, now)
            if wrong is not None and now - wrong >= hold:
                return self._wrong_way(goal, flipper, forward)
            if back is not None and now - back >= 2 * hold:
                return "segment %s fell back" % flipper
            if resting is not None and now - resting >= 2 * hold:
                return "segment %s came to rest on its edge" % flipper
            if stuck is not None and now - stuck >= 2 * hold:
                return "segment %s did not lift off (legs of %s stalled at %.0f deg)" % (
                    flipper, pusher, math.degrees(leg))
            if now - t0 > g["flip_timeout"]:
                return "segment %s did not land within %.1f s" % (flipper, g["flip_timeout"])
            yield None


def _task(part):
    """A motion from a part: None while `part` (a generator that returns its outcome) runs, then the outcome."""
    outcome = yield from part
    yield outcome


def _since(condition, since, now):
    """Bookkeeping of 'since when has this held': the start time while `condition` holds, else None."""
    if not condition:
        return None
    return now if since is None else since
