"""The Jacob's-ladder joint: the pivot pair switches passively, by the forces, without an energy jump."""

import mujoco
import pytest

from flipwalker import experiments, protocol
from flipwalker.design.params import MODEL_L

STEP = {"cmd": "step", "direction": "forward"}


def _energy(twin):
    data = mujoco.MjData(twin.model)
    data.qpos[:], data.qvel[:] = twin.data.qpos, twin.data.qvel
    mujoco.mj_forward(twin.model, data)
    return float(data.energy.sum())


@pytest.mark.parametrize("sensing, why", [
    ("robot", "segment b fell back after 2 tries"),  # the robot cannot see its legs stall: they "reach" 133 deg
    ("measured", "segment b did not lift off (legs of b stalled at"),  # a servo with feedback would
])
def test_too_little_leg_torque_cannot_lift_the_segment_and_nothing_switches(sensing, why):
    # below the lift-off torque (0.35 N m for a 250 mm segment, docs/paper-errata.md E6) the legs stall
    run = experiments.Run(MODEL_L.with_(name="weak", servo_stall_torque=0.3), sensing=sensing)
    twin, seq = run.twin, run.sequencer
    assert twin.sensing == sensing
    outcome = run.command(STEP, timeout=20.0)
    assert outcome.startswith("failed: flip failed: " + why), outcome
    assert twin.joint.switches == 0 and twin.joint.branch == 1
    assert seq.config["pose"] == "flat"


def test_enough_torque_lands_stacked_and_the_next_push_goes_over_the_other_pair(monkeypatch):
    run = experiments.Run(MODEL_L)
    twin, seq = run.twin, run.sequencer
    assert run.command(STEP, timeout=20.0) == protocol.DONE
    assert seq.config["pose"] == "stacked" and seq.config["top"] == "b"
    jumps = []
    settle = twin.joint.settle

    def watched(data, *speed):
        before = _energy(twin)
        moved = settle(data, *speed)
        if moved:
            jumps.append(abs(_energy(twin) - before))
        return moved

    monkeypatch.setattr(twin.joint, "settle", watched)
    switches, branch = twin.joint.switches, twin.joint.branch
    twin.advance(2.0)  # resting stacked, nothing pushing: the pivot stays where it is
    assert (twin.joint.switches, twin.joint.branch) == (switches, branch)
    assert run.command(STEP, timeout=20.0) == protocol.DONE
    xa, xb = twin.segment_pose("a")[0][0], twin.segment_pose("b")[0][0]
    assert xb - xa == pytest.approx(MODEL_L.segment_length, abs=0.01)  # b now lies in front of a
    assert twin.joint.branch == -1 and twin.joint.switches > switches
    # J: b is put on the other branch's rolling pose, at most joint.SNAP (0.5 mm) away: m g SNAP = 1.9 mJ
    # bounds the jump (0.12 mJ measured); the robot's potential energy changes by ~0.3 J per flip
    assert jumps and max(jumps) < 1e-3
    assert twin.max_joint_error < 1e-3
