"""The measured runs: flip-walking cycles on the floor and driving, against the paper's figures."""

import math

import pytest

from flipwalker import experiments, protocol
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.sim.joint import CableJoint
from flipwalker.sim.model import compile_model, geometry


@pytest.fixture(scope="module")
def flips():
    return experiments.run_flip(MODEL_L, cycles=4, seed=0)


def test_four_cycles_flip_walk_without_a_failed_flip(flips):
    assert flips.outcome == protocol.DONE
    assert flips.flips_ok == 16 and flips.flips_failed == 0
    assert flips.max_joint_error_m < 1e-3


@pytest.mark.parametrize("design", [MODEL_L, MODEL_S, MODEL_L.with_(name="near L", leg_length=0.165,
                                                                    servo_offset=0.025)], ids=["L", "S", "near L"])
def test_each_cycle_advances_two_segment_lengths(design):
    # leap-frogging moves each segment over the other: 2 segment lengths per cycle is the kinematic ideal,
    # and with the legs folded inside their segment nothing else moves the pair (docs/paper-errata.md E8)
    run = experiments.run_flip(design, cycles=3, seed=0)
    assert run.outcome == protocol.DONE and run.flips_failed == 0
    assert run.advance_per_cycle_m == pytest.approx(2 * design.segment_length, rel=0.05)
    assert run.max_joint_error_m < 1e-3
    assert run.speed_bl_per_s >= 0.2  # the paper's 0.2 BL/s or faster


def _lowest_leg_point(joint, design, turn, angle):
    """Height above the floor (m) of the lowest point of the top segment's legs, held at `angle`, when it
    has turned `turn` rad of step 2 about the front end pair (0 stacked, pi flat ahead; the bottom
    segment lies flat on its ends)."""
    g = geometry(design)
    bend = math.pi / 2 - turn / 2  # the joint's link turns half as far as the segment (rolling)
    x, z, th = joint.pose(-1, (bend, bend))
    lowest = float("inf")
    for share in (0.25, 0.5, 0.75, 1.0):
        r = share * (design.leg_length - design.leg_tip_radius)
        lx, lz = g.servo_x - r * math.cos(angle), -r * math.sin(angle)
        radius = design.leg_tip_radius if share == 1.0 else g.leg_radius
        lowest = min(lowest, g.end_radius + z - lx * math.sin(th) + lz * math.cos(th) - radius)
    return lowest


@pytest.mark.parametrize("design", [MODEL_L, MODEL_S, MODEL_L.with_(name="longest", leg_length=0.2032)],
                         ids=["L", "S", "longest legs that fold inside"])
def test_in_step_two_the_top_segments_folded_legs_stay_off_the_floor(design):
    # the legs fold inside their segment, short of its far end, the pivot of step 2 (Table 1's length is
    # one segment: E8); read as half of it, the paper's legs reached 91 mm past the end and sank 69 mm
    joint = CableJoint(compile_model(design), geometry(design).e, geometry(design).end_radius)
    turns = [math.radians(t) for t in range(0, 181, 3)]
    assert min(_lowest_leg_point(joint, design, t, 0.0) for t in turns) > 0


def test_same_seed_same_run_bit_for_bit(flips):
    again = experiments.run_flip(MODEL_L, cycles=4, seed=0)
    assert (again.distance_m, again.energy_j) == (flips.distance_m, flips.energy_j)


def test_driving_speed_is_near_the_papers():
    run = experiments.run_drive(MODEL_L, distance=1.0, seed=0)
    assert run.outcome == protocol.DONE
    assert run.speed_bl_per_s == pytest.approx(MODEL_L.trial.drive_speed_bl_per_s, rel=0.25)


def test_backward_from_flat_vaults_the_pair_forward_so_the_sequencer_refuses_it():
    # the leading segment's legs meet the floor 24 mm ahead of its rear hinge: that push lifts its rear
    # end, not its front, and the pair vaults forward over a's front end (docs/paper-errata.md E8)
    run = experiments.Run(MODEL_L)
    x0 = run.twin.centroid()[0]
    with pytest.raises(ValueError, match="cannot flip backward from flat"):
        run.sequencer.start(protocol.parse_command({"cmd": "step", "direction": "backward"}))
    run.sequencer.refusal = lambda command: None  # what the push does, tried anyway
    outcome = run.command({"cmd": "step", "direction": "backward"}, timeout=20.0)
    assert outcome == "failed: segment a turned over forward, not backward"
    assert run.twin.centroid()[0] - x0 > MODEL_L.segment_length  # forward, not back


def test_a_backward_step_off_the_stack_turns_the_top_segment_back_behind():
    # the top segment's own legs, swung toward the bottom one, lever it back over the near end pair
    run = experiments.Run(MODEL_L)
    assert run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) == protocol.DONE
    assert run.command({"cmd": "step", "direction": "backward"}, timeout=20.0) == protocol.DONE
    assert run.sequencer.config["lead"] == "a" and run.sequencer.flips_failed == 0
    xa, xb = run.twin.segment_pose("a")[0][0], run.twin.segment_pose("b")[0][0]
    assert xa - xb == pytest.approx(MODEL_L.segment_length, abs=0.01)  # back where it came from


def _yaw(quat):
    w, x, y, z = quat
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def test_turn_on_the_spot_goes_left_for_positive_speed_and_right_for_negative():
    # flat, segment b drags its rounded ends 250 mm behind the wheels: 4.9 deg in 1 s at full duty
    run = experiments.Run(MODEL_L)
    assert run.command({"cmd": "turn", "speed": 1.0, "duration": 1.0}, timeout=3.0) == protocol.DONE
    left = _yaw(run.twin.segment_pose("a")[1])
    assert left > 2.5
    assert run.command({"cmd": "turn", "speed": -1.0, "duration": 1.0}, timeout=3.0) == protocol.DONE
    assert _yaw(run.twin.segment_pose("a")[1]) < left - 2.5


def test_stacked_the_robot_turns_on_its_wheels_fast():
    # b on top of a: the wheels carry the weight and nothing drags (168 deg in 1 s): reorient stacked
    run = experiments.Run(MODEL_L)
    assert run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) == protocol.DONE
    assert run.command({"cmd": "turn", "speed": 1.0, "duration": 0.5}, timeout=3.0) == protocol.DONE
    assert _yaw(run.twin.segment_pose("a")[1]) > 40


def test_a_slower_servo_still_flip_walks_when_the_legs_fold_only_at_their_push_angle():
    # legs folded as soon as the segment passed upright dragged a slow servo's segment back (step 1 fell
    # back every time at 3 rad/s); Model S needs the servo's speed only for the pry of steps 2 and 4
    slow = experiments.run_flip(MODEL_S.with_(name="S, 3 rad/s servo", servo_no_load_speed=3.0), cycles=1)
    assert slow.outcome == protocol.DONE and slow.flips_ok == 4 and slow.flips_failed == 0


def test_the_pry_of_steps_two_and_four_needs_no_speed():
    # held slowly at the pry angle, the bottom segment's legs lift the stacked one past upright and over:
    # with legs folded inside their segment the pry reaches (it fell 3-5 deg short at half the length)
    run = experiments.Run(MODEL_L)
    assert run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) == protocol.DONE
    twin = run.twin
    servo = twin.model.jnt_dofadr[twin.model.joint("a_servo").id]
    for model in (twin.model, twin.joint.alt_model):  # the back-EMF line of a 0.5 rad/s servo
        model.dof_damping[servo] = MODEL_L.servo_stall_torque / 0.5
    twin.set_leg("a", run.sequencer.settings["pry_angle"])
    b, lifted = twin.model.body("b").id, 0.0
    for _ in range(300):
        twin.advance(0.02)
        lifted = max(lifted, math.degrees(math.acos(max(-1.0, min(1.0, -twin.data.xmat[b][8])))))
    assert lifted > 170


def test_gait_settings_can_be_overridden_for_experiments_and_a_typo_is_an_error():
    run = experiments.Run(MODEL_L, gait={"settle_time": 0.1})
    assert run.sequencer.settings["settle_time"] == 0.1
    assert run.sequencer.settings["push_angle"] == pytest.approx(math.radians(133))  # the design's stays
    with pytest.raises(ValueError, match="unknown gait setting settle"):
        experiments.Run(MODEL_L, gait={"settle": 0.1})


def test_automatic_flip_timing_keeps_every_flip_over_ten_seeds_and_walks_faster():
    """The next flip starts once the IMUs read quiet (landed_quiet), not after the fixed settle time."""
    for seed in range(10):
        fixed = experiments.run_flip(MODEL_L, cycles=2, seed=seed, gait={"landed_quiet": None})
        auto = experiments.run_flip(MODEL_L, cycles=2, seed=seed, gait={"landed_quiet": 0.04})
        assert (auto.outcome, auto.flips_failed, fixed.flips_failed) == ("done", 0, 0), seed
        assert auto.flips_ok == fixed.flips_ok == 8
        assert auto.sim_seconds < 0.9 * fixed.sim_seconds, (seed, auto.sim_seconds, fixed.sim_seconds)
        assert abs(auto.advance_per_cycle_m - fixed.advance_per_cycle_m) < 0.02  # the same flips, sooner
