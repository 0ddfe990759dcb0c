"""World: several FlipWalkers in one MuJoCo scene, each a gait.body.Body of its own over one MjData.

Two real robots share the physics and the clock and nothing else: each `Robot` has its own sensing (noise
and biases from its own seed), cable joint and switch, power model and leg estimates, and takes its own
Sequencer (or Controller). The World owns the model and the data and steps the physics once per tick for
all of them. The model is the single robot's MJCF (sim.model.robot_xml) attached once per robot under a
name prefix ("r1/", "r2/", ...) at its start pose; the robots collide with each other, every part with
every part (one is the ramp or the anchor of the other), and within each robot the contacts are the single
robot's (sim.model's contact bits, moved to bits of its own). A robot on a branch of its cable joint is
seen on that branch by the other robots' looks at theirs (CableJoint.mirrors).
"""

import math
import threading

import mujoco

from flipwalker.design.params import MODEL_L
from flipwalker.sim.model import FLOOR, robot_xml, scene_xml
from flipwalker.sim.twin import SETTLE_S, Twin

ROBOT_BITS = 9  # contact bits of one robot (sim.model: plates, cores, ends and legs of two segments, wheels)
MAX_ROBOTS = 3  # 1 + 9 x 3 of MuJoCo's 32 contact bits
SEED_STRIDE = 1_000_003  # robot i draws its noise from seed + i x SEED_STRIDE (robot 0: the world's seed)
OPTIONS = ("timestep", "integrator", "cone", "impratio", "noslip_iterations", "enableflags", "disableflags")


def _moved(bits, index):
    """A robot geom's contact bits moved to robot `index`'s own (the floor's bit stays)."""
    return ((bits & ~FLOOR) << (ROBOT_BITS * index)) | (bits & FLOOR)


def _all_bits(index):
    """Every contact bit of robot `index`."""
    return ((1 << ROBOT_BITS) - 1) << (1 + ROBOT_BITS * index)


def world_model(design=MODEL_L, terrain="floor", seed=0, starts=((0.0, 0.0, 0.0),)):
    """The scene with one robot per start (x m, y m, heading rad about z), robot i named "r<i+1>/..."."""
    if not 1 <= len(starts) <= MAX_ROBOTS:
        raise ValueError("a world holds 1 to %d robots, got %d" % (MAX_ROBOTS, len(starts)))
    scene = mujoco.MjSpec.from_string(scene_xml(design, terrain, robot_file=None, seed=seed))
    for index, (x, y, heading) in enumerate(starts):
        robot = mujoco.MjSpec.from_string(robot_xml(design))
        if index == 0:  # the robot's options (the scene has MuJoCo's defaults): kept by the parent on attach
            for name in OPTIONS:
                setattr(scene.option, name, getattr(robot.option, name))
        others = sum(_all_bits(j) for j in range(len(starts)) if j != index)
        for geom in robot.geoms:
            if geom.contype or geom.conaffinity:
                geom.contype = _moved(geom.contype, index)
                geom.conaffinity = _moved(geom.conaffinity, index) | others
        for key in list(robot.keys):
            robot.delete(key)  # the robot alone's home pose: the world starts from its own
        frame = scene.worldbody.add_frame(pos=[x, y, 0.0], quat=[math.cos(heading / 2), 0, 0, math.sin(heading / 2)])
        frame.attach_body(robot.body("a"), prefix(index), "")
    return scene.compile()


def prefix(index):
    """The name prefix of robot `index` (0-based): "r1/", "r2/", ..."""
    return "r%d/" % (index + 1)


class Robot(Twin):
    """One robot of a World: the Twin's Body, sensing, power and cable joint over the world's data. The
    world steps and resets the physics for all its robots."""

    def __init__(self, world, index, design, sensing):
        self.world, self.index, self.terrain = world, index, world.terrain
        self._robot(design, sensing, world.model, world.data, world.lock, prefix(index),
                    world.seed + SEED_STRIDE * index)

    def step(self, n=1):
        raise RuntimeError("a robot of a World does not step alone: step the World")

    def reset(self, seed=None, rewind=False):
        raise RuntimeError("a robot of a World does not reset alone: reset the World")


class World:
    """Robots in one MuJoCo world; `robots[i]` is robot i's Body. Steps, time and resets are the world's."""

    def __init__(self, design=MODEL_L, terrain="floor", seed=0, starts=((0.0, 0.0, 0.0),), sensing="robot"):
        self.design, self.terrain, self.seed = design, terrain, seed
        self.model = world_model(design, terrain, seed, starts)
        self.data = mujoco.MjData(self.model)
        self.lock = threading.RLock()
        self.robots = [Robot(self, i, design, sensing) for i in range(len(starts))]
        for robot in self.robots:
            robot.joint.mirrors = tuple(other.joint.alt_model for other in self.robots if other is not robot)
        self.timestep = self.robots[0].timestep
        mujoco.mj_forward(self.model, self.data)
        self.advance(SETTLE_S)
        d = self.data
        self._initial = (d.qpos.copy(), d.qvel.copy(), d.act.copy(), [r.joint.branch for r in self.robots])
        self._start = float(d.time)
        self.reset(seed)

    def now(self):
        return float(self.data.time)

    def steps_in(self, seconds):
        return self.robots[0].steps_in(seconds)

    def advance(self, seconds):
        self.step(self.steps_in(seconds))

    def reset(self, seed=None, rewind=False):
        """Back to the settled start, every robot as Twin.reset puts one (its seed: seed + i x SEED_STRIDE)."""
        if seed is not None:
            self.seed = seed
        qpos, qvel, act, branches = self._initial
        clock = self._start if rewind else float(self.data.time)
        mujoco.mj_resetData(self.model, self.data)
        self.data.time = clock
        self.data.qpos[:], self.data.qvel[:], self.data.act[:] = qpos, qvel, act
        for robot, branch in zip(self.robots, branches):
            robot.seed = self.seed + SEED_STRIDE * robot.index
            robot._fresh(branch, rewind)
        mujoco.mj_forward(self.model, self.data)

    def step(self, n=1):
        """Advance the physics n steps for every robot: Twin.step's runs of steps in C, broken where any
        robot's joint wants a look or a watch, or its power a sample."""
        m, d, step, robots = self.model, self.data, mujoco.mj_step, self.robots
        while n > 0:
            if any(r._watch for r in robots):
                k = 1
            else:
                k = min([n] + [r._to_look for r in robots] + [r._to_sample for r in robots])
            step(m, d, k)
            n -= k
            for r in robots:
                r._to_look -= k
                r._to_sample -= k
                if r._watch:
                    r._watch = r.joint.watch(d)
                if not r._to_sample:
                    r._to_sample = r._account()
                if not r._to_look:
                    r._to_look = r._look()
        robots[0]._check()
