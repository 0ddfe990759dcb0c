"""The exported MJCF: every scene loads and survives random controls with no warning and no NaN."""

import mujoco
import numpy as np
import pytest

from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.sim.model import compile_model, robot_xml, scene_xml


@pytest.mark.parametrize("design", [MODEL_L, MODEL_S, MODEL_L.with_(name="long", leg_length=0.2)],
                         ids=["L", "S", "custom"])
def test_exported_scene_loads_and_steps_with_random_controls(tmp_path, design):
    (tmp_path / "flipwalker.xml").write_text(robot_xml(design))
    (tmp_path / "scene.xml").write_text(scene_xml(design))
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "scene.xml"))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    low, high = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    for _ in range(30):  # 3 s: a new random command every 0.1 s
        data.ctrl[:] = rng.uniform(low, high)
        mujoco.mj_step(model, data, 100)
        assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    assert sum(w.number for w in data.warning) == 0


def test_model_has_the_design_mass_and_the_cable_as_one_equality():
    model = compile_model(MODEL_L)
    assert model.body_mass.sum() == pytest.approx(MODEL_L.mass, rel=1e-6)
    # the discrete integrator takes a cable stiffer than twice the step as given (the others clamp it)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_DISCRETE
    assert model.eq_solref[0][0] < 2 * model.opt.timestep and model.neq == 1  # the roll; the link is rigid


def test_the_robot_alone_has_no_floor_or_light_and_its_classes_give_both_servos_the_designs_servo():
    design = MODEL_L.with_(servo_stall_torque=3.1)  # not the preset's: the figures below come from the design
    robot = mujoco.MjModel.from_xml_string(robot_xml(design))  # as a scene includes it
    assert robot.nlight == 0 and mujoco.mjtGeom.mjGEOM_PLANE not in robot.geom_type
    assert {robot.body(i).name for i in range(robot.nbody)} >= {"a", "cable_link", "b"}
    for segment in ("a", "b"):  # the "servo" class, on each segment's joint and position actuator
        joint, servo = robot.joint(segment + "_servo"), robot.actuator("servo_" + segment)
        dof = joint.dofadr[0]
        assert robot.dof_damping[dof] == pytest.approx(3.1 / design.servo_no_load_speed)
        assert robot.dof_armature[dof] > 0 and robot.dof_frictionloss[dof] > 0
        assert joint.range[1] > design.theta_max  # the hard stop lies beyond the commanded range
        assert servo.ctrlrange[1] == pytest.approx(np.radians(135)) and servo.forcerange[1] == pytest.approx(3.1)
        assert servo.gainprm[0] == -servo.biasprm[1] > 0  # a position servo: kp (q_target - q)
    friction = {name: robot.geom(name).friction[0] for name in ("a_plate", "b_leg_l", "wheel_left")}
    assert friction == {"a_plate": 0.35, "b_leg_l": 0.6, "wheel_left": 0.9}  # shell, leg, tyre classes


def test_unknown_terrain_is_refused():
    with pytest.raises(ValueError, match="unknown terrain 'lava'"):
        compile_model(MODEL_L, "lava")


@pytest.mark.parametrize("terrain", sorted(__import__("flipwalker.sim.terrain", fromlist=["x"]).TERRAINS))
def test_every_terrain_holds_the_robot_and_survives_random_legs(terrain):
    from flipwalker.sim import Twin

    twin = Twin(terrain=terrain, seed=4)
    assert twin.segment_pose("a")[0][2] > -0.01  # it starts on the ground, not inside it
    rng = np.random.default_rng(4)
    for _ in range(10):
        twin.set_leg("a", float(rng.uniform(-2.3, 2.3)))
        twin.set_leg("b", float(rng.uniform(-2.3, 2.3)))
        twin.advance(0.1)
    assert twin.max_joint_error < 1e-3


def test_solver_settings_fit_the_step_and_the_gait():
    from flipwalker.gait import GAIT_DT

    model = compile_model(MODEL_L)
    dt = model.opt.timestep
    assert GAIT_DT / dt == pytest.approx(round(GAIT_DT / dt))  # a gait tick is a whole number of steps
    assert (model.geom_solref[:, 0] >= 2 * dt - 1e-12).all()  # no contact stiffer than the step resolves
