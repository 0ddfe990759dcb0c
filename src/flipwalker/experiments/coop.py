"""Two robots climb together (paper Section IV-B, Figs. 7 and 8), and one robot alone on the same obstacle.

Two robots in one World (sim.physics), each with its own Sequencer, one behind the other on the floor before
the obstacle: the 80 mm stage (a terrain.Step with room on top for both) or the slotted wood frame
(paper.FRAME high: terrain.SlottedFrame). A small planner sequences them from what they sense - each
estimator's pose, each segment's IMU, the drives it commanded, the flips it completed - and from what the
operator knows: the obstacle's height and how far ahead of each robot its face stands. No simulator state enters a
decision; the simulator only measures the outcome.

1. The assistant drives to the face until it lies still with its wheels on (pressed against the face),
   and forms a ramp: flat (its top about t + 3 mm up) or, where the step left above a flat ramp would
   exceed eq. (3)'s climbing height, stacked (about 2 t up).
2. The climber flip-walks forward onto the ramp and from it onto the obstacle. Its position is dead
   reckoned: every flip that ends stacked moves its rear end one segment length on. It stops lying flat
   with its rear end past the face.
3. Over a flat ramp, the assistant then climbs after it, alone, by the climb_step maneuver: on a stage one
   robot climbs, both end on top; above that it stays below. No help up is built: whichever robot goes last
   must make the climbing flip from the floor with nobody under it (CHANGELOG: what was tried).

`run_coop` also tries one robot alone on the same obstacle (experiments.step.run_step from each of its
approaches): `single_robot_success`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from flipwalker import protocol
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Record, conditions, counted, highest
from flipwalker.experiments.step import APPROACH, APPROACHES, MANEUVER_TIMEOUT_S, on_top_above, run_step
from flipwalker.sim.model import WHEEL_DROP

OBSTACLES = ("stage", "frame")
FACE = 0.6  # m: where the obstacle's face stands (the assistant starts ASSIST_GAP short of it)
ASSIST_GAP = 0.05  # m between the assistant's front and the face at the start
CLIMB_GAP = APPROACH  # m between the climber's front and the assistant's rear at the start (step.py's default)
PRESSED_S = 0.3  # s the assistant must lie still with its wheels on to count as pressed against the face
DRIVE_LIMIT_S = 3.0  # s of driving to the face before the planner gives up
MAX_FLIPS = 16  # per climb
FOLLOW = "the assistant climbs alone"  # the phase after the climber's, where the assistant tries


def obstacle(kind: str, height: float, face: float = FACE):
    """The terrain of `kind` ("stage": a Step with room on top for two robots; "frame": the slotted frame)."""
    from flipwalker.sim.terrain import OBSTACLE_TOP as TOP  # the climber moves on, leaving the assistant room
    from flipwalker.sim.terrain import SlottedFrame, Step

    if kind not in OBSTACLES:
        raise ValueError("unknown obstacle %r; known: %s" % (kind, ", ".join(OBSTACLES)))
    return Step(height, face, TOP) if kind == "stage" else SlottedFrame(height, face, TOP)


def _shape(kind: str):
    """obstacle() as run_step's `obstacle(height, face, ground=...)`."""
    return lambda height, face, ground="floor": obstacle(kind, height, face)


@dataclass
class CoopResult(Record):
    """One cooperative try. Heights and positions m, times s; phases: [robot, name, start s, end s, outcome]."""

    model: str
    obstacle: str
    height_m: float
    seed: int
    ramp: str  # the assistant's pose as the climber's ramp: "flat" or "stacked"
    success: bool  # the climber lies flat on the obstacle's top
    assistant_up: bool  # the assistant too, after its own climb
    single_robot_success: bool  # one robot alone climbed it from one of the approaches
    single_robot: list  # [approach m, climbed, outcome] of each of one robot's walks
    climber_heights_m: list  # the climber's segment centres above the floor at the end of its climb
    flips: int
    outcome: str
    sim_seconds: float
    phases: list = field(default_factory=list)
    operator_seconds: float = 0.0  # of sim_seconds, the operator's waits between commands (run --operator S)


class Crew:
    """The World's robots, each with its own Sequencer, ticked together at the gait rate."""

    def __init__(self, design, terrain, seed, starts, hook=None):
        from flipwalker.experiments.operator import Operator
        from flipwalker.gait.sequencer import Sequencer
        from flipwalker.sim.loop import GaitLoop
        from flipwalker.sim.physics import World

        from flipwalker.sim.physics import robot_seed
        from flipwalker.sim.profile import sequencer_settings
        from flipwalker.sim.trials import draw

        now = conditions()
        trials = [draw(robot_seed(seed, i)) for i in range(len(starts))] if now.spread else None
        self.world = World(design, terrain, seed, starts, trials=trials, profile=now.profile)
        settings = sequencer_settings(design, now.profile)
        self.sequencers = [Sequencer(r, settings) for r in self.world.robots]
        hooks = [] if hook is None else [lambda outcomes: hook(self.world)]
        self.loop = GaitLoop(self.world, self.sequencers, hooks=hooks)
        # one operator commands both robots (experiments.operator: a wait before each command after the first)
        self.operator = Operator(now.operator_s, seed if trials else None) if now.operator_s > 0 else None

    def tick(self):
        """One gait tick of every robot (sim.loop.GaitLoop); their outcomes."""
        return self.loop.tick()

    def command(self, robot, obj, timeout=STEP_TIMEOUT_S, until=None):
        """Run one protocol command on `robot` to its outcome; `until()` true ends it early as done."""
        sequencer, command = self.sequencers[robot], protocol.parse_command(obj)
        if self.operator is not None:
            self.operator.before_command(self.world.now, self.tick)
        sequencer.start(command)
        end = self.world.now() + timeout
        while self.world.now() < end:
            outcome = self.tick()[robot]
            if outcome is not None:
                return outcome
            if until is not None and until():
                sequencer.halt()
                return protocol.DONE
        sequencer.halt()
        return "failed: timeout after %.1f s" % timeout


class Planner:
    """The two robots' moves from their sensed states, the obstacle's height and where its face stands."""

    def __init__(self, crew: Crew, design: Design, height: float, ahead: list):
        self.crew, self.design, self.height = crew, design, height
        self.rear = [-a - 2 * design.segment_length for a in ahead]  # each robot's rear end, m past the face
        self.ramp = ramp_for(design, height)
        self.phases, self.t0 = [], crew.world.now()
        self.on_flip = None  # on_flip(robot) after each flip of a climb that landed (coop_sensing's altimeter)

    def follows(self) -> bool:
        """Whether the assistant climbs after the climber: over a flat ramp (room to back off and climb)."""
        return self.ramp == "flat"

    def _phase(self, robot, name, run):
        start = self.crew.world.now() - self.t0
        outcome = run()
        self.phases.append([robot, name, round(start, 2), round(self.crew.world.now() - self.t0, 2), outcome])
        return outcome

    def pressed(self, robot):
        """A condition: the robot has lain still for PRESSED_S while driving (its wheels against a face)."""
        est, since = self.crew.sequencers[robot].estimator, [None]

        def condition():
            now = self.crew.world.now()
            since[0] = (since[0] or now) if est.still["a"] and est.still["b"] else None
            return since[0] is not None and now - since[0] >= PRESSED_S
        return condition

    def to_face(self, robot):
        """Drive forward until pressed against the face; the rear end is then two segments behind it. Wheels
        that spin against the face (a drawn robot's tyres, its nose on the corner) keep the IMUs shaking, so
        pressed() never holds: a drive of DRIVE_LIMIT_S that by dead reckoning covered twice the distance the
        operator told has met the face all the same."""
        def run():
            end = self.crew.world.now() + DRIVE_LIMIT_S
            pressed = self.pressed(robot)
            while self.crew.world.now() < end:
                drive = {"cmd": "drive", "left": 1.0, "right": 1.0, "duration": protocol.MAX_DRIVE_S}
                if self.crew.command(robot, drive, until=pressed) != protocol.DONE:
                    return "failed: the drive did not end"
                if pressed():
                    break
            else:  # never pressed: at the face only if dead reckoning says so
                told = -self.rear[robot] - 2 * self.design.segment_length
                if DRIVE_LIMIT_S * self.crew.sequencers[robot].settings["drive_speed"] < 2 * told:
                    return "failed: not pressed against the face after %.1f s" % DRIVE_LIMIT_S
            self.rear[robot] = -2 * self.design.segment_length
            return protocol.DONE
        return self._phase(robot, "drive to the face", run)

    def form_ramp(self, robot):
        if self.ramp == "flat":
            return protocol.DONE
        return self._phase(robot, "stack: a ramp two segments high", lambda: self.crew.command(robot, STEP))

    def follow(self, robot):
        """The assistant climbs alone by the climb_step maneuver, from where it lies pressed against the face:
        the maneuver senses the face itself (the wheels stall), backs off by the gait's own drive speed and
        climbs until both segments lie level past the edge. (A back-off timed by the wheels' no-load speed
        and a dead-reckoned plain climb left the start to chance: at MuJoCo 4.2 a flip landed behind.)"""
        command = {"cmd": "climb_step", "max_distance": DRIVE_LIMIT_S * self.crew.sequencers[robot].settings["drive_speed"]}
        return self._phase(robot, FOLLOW, lambda: self.crew.command(robot, command, MANEUVER_TIMEOUT_S))

    def climb(self, robot, name, past=0.0):
        """Flip-walk until lying flat with the dead-reckoned rear end `past` m past the face (or a flip fails)."""
        sequencer = self.crew.sequencers[robot]

        def run():
            for _ in range(MAX_FLIPS):
                outcome = self.crew.command(robot, STEP)
                if outcome != protocol.DONE:
                    return outcome
                if self.on_flip is not None:
                    self.on_flip(robot)
                if sequencer.estimator.pose == "stacked":
                    self.rear[robot] += self.design.segment_length
                elif self.rear[robot] > past:
                    return protocol.DONE
            return "failed: not past the face after %d flips" % MAX_FLIPS
        return self._phase(robot, name, run)


def _on_top(robot, height: float, face: float) -> bool:
    """Measured, not sensed: both segments lie on the obstacle's top (centres beyond the face and high enough,
    as experiments.step counts a climb)."""
    above = on_top_above(robot.design, height)
    return all(robot.segment_pose(s)[0][2] > above and robot.segment_pose(s)[0][0] > face for s in "ab")


def single_try(design: Design, kind: str, height: float, seed: int = 0) -> dict:
    """One robot alone at the obstacle, from each of step.APPROACHES: {approach m: the walk's outcome}."""
    return {a: run_step(design, height, a, seed, obstacle=_shape(kind)) for a in APPROACHES}


def starts(design: Design) -> tuple:
    """The two robots' start poses (segment a's centre, a leading): the assistant ASSIST_GAP short of the face,
    the climber CLIMB_GAP behind it."""
    assist = FACE - design.segment_length / 2 - ASSIST_GAP
    return (assist, 0.0, 0.0), (assist - 2 * design.segment_length - CLIMB_GAP, 0.0, 0.0)


def ramp_for(design: Design, height: float) -> str:
    """The ramp a `height` m obstacle takes: flat where the step left above a flat robot (its top t plus its
    wheels' drop) is within eq. (3)'s climbing height, else stacked."""
    from flipwalker.design.climbing import climbing_height

    return "flat" if height - (design.segment_thickness + WHEEL_DROP) <= climbing_height(design) else "stacked"


def told(crew: Crew, design: Design, height: float):
    """The planner the operator tells the height and the distances, and its steps."""
    seg = design.segment_length
    planner = Planner(crew, design, height, [ASSIST_GAP, ASSIST_GAP + 2 * seg + CLIMB_GAP])
    room = 2 * seg if planner.ramp == "flat" else 0.0  # on, to leave the assistant room to follow
    return planner, (lambda: planner.to_face(0), lambda: planner.form_ramp(0),
                     lambda: planner.climb(1, "climb over the ramp onto the top", room))


def run_coop(design: Design = MODEL_L, kind: str = "stage", height: float | None = None, seed: int = 0,
             hook=None, progress=None, plan=None) -> CoopResult:
    """Two robots at the obstacle (the paper's height by default), and one alone: see the module docstring.
    `plan(crew, design)` gives the planner and its steps (default: told(), the operator's height)."""
    from flipwalker import paper

    height = (paper.STAGE.si if kind == "stage" else paper.FRAME.si) if height is None else height
    crew = Crew(design, obstacle(kind, height), seed, starts(design), hook)
    planner, steps = (plan or (lambda c, d: told(c, d, height)))(crew, design)
    outcome = protocol.DONE
    for i, step in enumerate(steps):
        outcome = step()
        if progress is not None:
            progress(i + 1, len(steps) + 2)
        if outcome != protocol.DONE:
            break
    climber, assistant = crew.world.robots[1], crew.world.robots[0]
    up = outcome == protocol.DONE and _on_top(climber, height, FACE)
    heights = [climber.segment_pose(s)[0][2] for s in "ab"]
    if up and planner.follows():  # a stacked ramp lies at the face, no room to back off and climb
        planner.follow(0)
    if progress is not None:
        progress(len(steps) + 1, len(steps) + 2)
    alone = single_try(design, kind, height, seed)
    if progress is not None:
        progress(len(steps) + 2, len(steps) + 2)
    if outcome == protocol.DONE and not up:
        outcome = "failed: the climber is not on the top"
    flips = sum(s.flips_ok + s.flips_failed for s in crew.sequencers)
    return CoopResult(design.name, kind, height, seed, planner.ramp, up, _on_top(assistant, height, FACE),
                      any(r.climbed for r in alone.values()), [[a, r.climbed, r.outcome] for a, r in alone.items()],
                      heights, flips, outcome, crew.world.now() - planner.t0, planner.phases,
                      crew.operator.waited if crew.operator is not None else 0.0)


def lowest_single_failure(design: Design, kind: str, start: float, seed: int = 0, scan: float = 0.005,
                          resolution: float = 0.001, progress=None):
    """The lowest height one robot alone fails from every approach above the highest it climbs from `start`
    up (harness.highest: `scan` apart, then bisection to `resolution`); (that height m, its tries) or None
    up to Step.MAX_HEIGHT."""
    from flipwalker.sim.terrain import Step

    attempt, _ = counted(lambda h: _Climbed(single_try(design, kind, h, seed)), progress)
    worst = highest(attempt, start, Step.MAX_HEIGHT, scan, resolution).failed
    return None if worst is None else (worst[0], worst[1].tries)


class _Climbed:
    """single_try's walks as harness.highest reads a result: climbed from any approach."""

    def __init__(self, tries):
        self.tries, self.climbed = tries, any(r.climbed for r in tries.values())


def coop_trial(design: Design = MODEL_L, kind: str = "stage", height: float | None = None, seed: int = 0,
               hook=None, progress=None) -> dict:
    """run_coop at the obstacle, and where one robot alone climbs it, the lowest height found that one robot
    fails (lowest_single_failure) with two robots on that too: {**run_coop's dict, "lowest_failed": None or
    {"height_m", "single_robot": [[approach m, climbed, outcome]], "coop": run_coop's dict there}}."""
    run = run_coop(design, kind, height, seed, hook, progress)
    found = None
    if run.single_robot_success:
        found = lowest_single_failure(design, kind, run.height_m, seed)
    lowest = None
    if found is not None:
        h, tries = found
        lowest = {"height_m": h, "single_robot": [[a, r.climbed, r.outcome] for a, r in tries.items()],
                  "coop": run_coop(design, kind, h, seed).as_dict()}
    return {**run.as_dict(), "lowest_failed": lowest}
