"""sim.physics.World: two robots in one MuJoCo world, each its own Body, Sequencer, cable joint and seed."""

import pytest

from flipwalker import protocol
from flipwalker.design.params import MODEL_L
from flipwalker.gait.sequencer import Sequencer
from flipwalker.gait.settings import settings_for
from flipwalker.sim import Twin
from flipwalker.sim.terrain import SlottedFrame
from flipwalker.sim.physics import World

APART = ((0.0, 0.0, 0.0), (0.0, 0.5, 0.0))  # side by side, 0.5 m apart: they never meet


def _tick(world, sequencers, ticks):
    outcomes = [[] for _ in sequencers]
    for _ in range(ticks):
        for done, sequencer in zip(outcomes, sequencers):
            outcome = sequencer.tick()
            if outcome is not None:
                done.append(outcome)
        world.step(world.steps_in(0.02))
    return outcomes


def test_the_world_holds_two_prefixed_robots_and_each_reads_its_own_parts():
    world = World(MODEL_L, "floor", 0, APART)
    names = {world.model.body(i).name for i in range(world.model.nbody)}
    assert {"r1/a", "r1/b", "r2/a", "r2/b"} <= names and "a" not in names
    assert [world.model.actuator(i).name for i in range(world.model.nu)][4:] == [
        "r2/servo_a", "r2/servo_b", "r2/wheel_left", "r2/wheel_right"]
    one, two = world.robots
    assert abs(one.segment_pose("a")[0][1]) < 1e-3 and abs(two.segment_pose("a")[0][1] - 0.5) < 1e-3
    two.set_leg("a", 0.5)
    assert world.data.ctrl[world.model.actuator("r2/servo_a").id] == 0.5
    assert world.data.ctrl[world.model.actuator("r1/servo_a").id] == 0.0
    assert not hasattr(one, "step") and not hasattr(one, "reset")  # a body: the World steps and resets it


def test_both_robots_walk_independently_each_with_its_own_sequencer():
    world = World(MODEL_L, "floor", 0, APART)
    walker, driver = (Sequencer(r, settings_for(MODEL_L)) for r in world.robots)
    walker.start(protocol.parse_command({"cmd": "flip_forward", "steps": 2}))
    driver.start(protocol.parse_command({"cmd": "drive", "left": 1.0, "right": 1.0, "duration": 1.0}))
    x0 = [r.centroid()[0] for r in world.robots]
    outcomes = _tick(world, [walker, driver], 150)
    assert outcomes == [[protocol.DONE], [protocol.DONE]]
    assert walker.flips_ok == 2 and driver.flips_ok == 0
    moved = [r.centroid()[0] - x for r, x in zip(world.robots, x0)]
    assert 0.2 < moved[0] < 0.3  # two flips: one segment length
    assert moved[1] > 0.1 and world.robots[1].joint.switches == 0  # the wheels, not the legs


def test_robots_collide_one_pushes_the_other():
    world = World(MODEL_L, "floor", 0, ((0.6, 0.0, 0.0), (0.0, 0.0, 0.0)))  # r2 0.1 m behind r1
    ahead, behind = world.robots
    x0 = ahead.centroid()[0]
    behind.set_wheels(1.0, 1.0)
    world.advance(2.0)
    assert ahead.centroid()[0] - x0 > 0.02  # pushed on
    rear_of_ahead = ahead.segment_pose("b")[0][0] - MODEL_L.segment_length / 2
    assert behind.segment_pose("a")[0][0] + MODEL_L.segment_length / 2 < rear_of_ahead + 0.01  # not through


def test_a_world_is_deterministic_for_a_seed_and_rewinds_bit_for_bit():
    def walk(world):
        sequencers = [Sequencer(r, settings_for(MODEL_L)) for r in world.robots]
        for s in sequencers:
            s.start(protocol.parse_command({"cmd": "flip_forward", "steps": 2}))
        _tick(world, sequencers, 120)
        return world.data.qpos.tobytes(), [r.imu("a") for r in world.robots]

    world = World(MODEL_L, "floor", 3, APART)
    first = walk(world)
    assert walk(World(MODEL_L, "floor", 3, APART)) == first
    world.reset(3, rewind=True)
    assert walk(world) == first
    assert walk(World(MODEL_L, "floor", 4, APART))[1] != first[1]  # another seed, other noise
    assert first[1][0] != first[1][1]  # each robot its own noise


def test_one_robot_in_a_world_runs_bit_for_bit_as_the_single_twin():
    twin, world = Twin(MODEL_L, seed=2), World(MODEL_L, "floor", 2)
    runs = []
    for body, step in ((twin, twin.step), (world.robots[0], world.step)):
        sequencer = Sequencer(body, settings_for(MODEL_L))
        sequencer.start(protocol.parse_command({"cmd": "flip_forward", "steps": 2}))
        for _ in range(120):
            sequencer.tick()
            step(4)
        runs.append((body.data.qpos.tobytes(), body.power.energy, body.imu("b")))
    assert runs[0] == runs[1]


def test_a_robots_branch_is_seen_by_the_other_robots_looks():
    world = World(MODEL_L, "floor", 0, APART)
    one, two = world.robots
    two.joint.set_branch(-1)
    link = world.model.body("r2/cable_link").id
    assert (one.joint.alt_model.body_pos[link] == world.model.body_pos[link]).all()
    assert (two.joint.alt_model.body_pos[link] != world.model.body_pos[link]).any()


def test_the_slotted_frame_has_beams_with_open_slots_and_refuses_bad_sizes():
    frame = SlottedFrame(0.1387, 0.6, length=0.32)
    beams = [g for g in frame.geoms() if "beam" in g]
    assert len(beams) == 5  # 40 mm beams every 70 mm over 0.32 m: 30 mm slots between
    assert 'pos="0.6200 0.0000 0.0693" size="0.0200' in beams[0] and 'pos="0.6900 ' in beams[1]
    for bad in ({"height": 0.0}, {"height": 0.5}, {"slot": -0.01}, {"ground": "lava"}):
        with pytest.raises(ValueError):
            SlottedFrame(**{"height": 0.1, "face": 0.6, **bad})
