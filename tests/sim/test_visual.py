"""The robot's look (sim.visual): shapes that are seen only, so the physics and the onboard view are the
collision geoms' alone, and that follow each design's own dimensions."""

import math

import mujoco
import numpy as np
import pytest

from flipwalker.design.params import MODEL_L, MODEL_S, with_plate
from flipwalker.sim.model import robot_xml, scene_xml
from flipwalker.sim.visual import COLLISION_GROUP, VISUAL_GROUP, collision_option

CUSTOM = with_plate(MODEL_L.with_(name="custom", segment_length=0.3, width=0.09, leg_length=0.22,
                                  wheel_radius=0.035))
DESIGNS = pytest.mark.parametrize("design", [MODEL_L, MODEL_S, CUSTOM], ids=["L", "S", "custom"])
SPOIL = {"massive": ('conaffinity="0" density="0"', 'conaffinity="0"'),  # visual geoms at water's density
         "touching": ('contype="0" conaffinity="0"', 'contype="1" conaffinity="1"')}  # against the floor's bit


def _models(design, xml=None):
    """(the scene as built, the same scene with every VISUAL_GROUP geom deleted) for the robot MJCF `xml`."""
    assets = {"flipwalker.xml": (xml or robot_xml(design)).encode()}
    full = mujoco.MjModel.from_xml_string(scene_xml(design), assets)
    spec = mujoco.MjSpec.from_string(scene_xml(design), include=assets)
    for geom in [g for g in spec.geoms if g.group == VISUAL_GROUP]:
        spec.delete(geom)
    return full, spec.compile()


def _physics(model):
    """Every array the dynamics reads from the bodies and the geoms that can touch."""
    touching = [g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]]
    arrays = {name: getattr(model, name) for name in ("body_mass", "body_inertia", "body_ipos", "body_iquat")}
    for name in ("geom_bodyid", "geom_type", "geom_size", "geom_pos", "geom_quat", "geom_contype",
                 "geom_conaffinity", "geom_friction", "geom_solref", "geom_solimp", "geom_margin"):
        arrays[name] = getattr(model, name)[touching]
    return arrays


def _same(a, b):
    pa, pb = _physics(a), _physics(b)
    return a.nbody == b.nbody and all(pa[k].shape == pb[k].shape and np.array_equal(pa[k], pb[k]) for k in pa)


def _walk(model, steps=400):
    """qpos after `steps` steps (2 s) from home with the legs swinging and the wheels driving."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for i in range(steps):
        swing = math.sin(2 * math.pi * i * model.opt.timestep)
        data.ctrl[:] = (1.5 * swing, -1.5 * swing, 0.6, -0.4)
        mujoco.mj_step(model, data)
    return data.qpos.copy()


@DESIGNS
def test_the_look_changes_no_mass_no_contact_and_no_step(design):
    full, bare = _models(design)
    looks = [g for g in range(full.ngeom) if full.geom_group[g] == VISUAL_GROUP]
    touching = [g for g in range(full.ngeom) if full.geom_bodyid[g] != 0  # the terrain hangs off the world
                and (full.geom_contype[g] or full.geom_conaffinity[g])]
    assert len(looks) > 2 * len(touching)  # more than a twin of each collision shape
    assert all(full.geom_contype[g] == full.geom_conaffinity[g] == 0 for g in looks)
    assert {int(full.geom_group[g]) for g in touching} == {COLLISION_GROUP}
    assert _same(full, bare)
    assert np.array_equal(_walk(full), _walk(bare))


@pytest.mark.parametrize("spoil", SPOIL, ids=list(SPOIL))
def test_the_check_sees_a_visual_geom_that_weighs_or_touches(spoil):
    old, new = SPOIL[spoil]
    xml = robot_xml(MODEL_L)
    assert old in xml
    full, bare = _models(MODEL_L, xml.replace(old, new))
    assert not _same(full, bare)


def _extent(model, data, body, group):
    """(low, high) corners in the world of the box round `body`'s geoms of `group`."""
    corners = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == model.body(body).id and model.geom_group[g] == group:
            rotation = data.geom_xmat[g].reshape(3, 3)
            centre = data.geom_xpos[g] + rotation @ model.geom_aabb[g, :3]
            half = np.abs(rotation) @ model.geom_aabb[g, 3:]
            corners += [centre - half, centre + half]
    return np.min(corners, axis=0), np.max(corners, axis=0)


@DESIGNS
def test_each_design_gets_its_own_look(design):
    model, _ = _models(design)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)  # level, legs folded
    mujoco.mj_forward(model, data)
    low, high = _extent(model, data, "b", VISUAL_GROUP)
    assert high[0] - low[0] == pytest.approx(design.segment_length, abs=2e-3)  # cables stand 0.6 mm proud
    assert high[1] - low[1] == pytest.approx(design.width, abs=1e-9)
    assert high[2] - low[2] == pytest.approx(design.segment_thickness, abs=2e-3)
    pivot = data.xpos[model.body("b_legs").id][0]
    leg_low, _ = _extent(model, data, "b_legs", VISUAL_GROUP)
    assert pivot - leg_low[0] == pytest.approx(design.leg_length, abs=1e-9)  # to the tip's far side
    wheel_low, wheel_high = _extent(model, data, "wheel_left", VISUAL_GROUP)
    assert wheel_high[2] - wheel_low[2] == pytest.approx(2 * design.wheel_radius, abs=1e-9)


def _pose(model, data, flip):
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    if flip:  # b raised 110 degrees about the rear pair, legs out
        for joint, angle in (("cable_hinge", 55), ("b_hinge", 55), ("a_servo", 40), ("b_servo", -70)):
            data.qpos[model.joint(joint).qposadr[0]] = math.radians(angle)
    mujoco.mj_forward(model, data)


@pytest.mark.parametrize("flip", [False, True], ids=["home", "mid-flip"])
def test_the_onboard_camera_sees_nothing_of_its_housing(flip):
    from flipwalker.sim.camera import lean_renderer

    model, _ = _models(MODEL_L)
    data = mujoco.MjData(model)
    _pose(model, data, flip)
    hidden = mujoco.MjvOption()
    hidden.geomgroup[VISUAL_GROUP] = 0
    with lean_renderer(model, 320, 240) as renderer:
        frames = []
        for option in (None, hidden):
            renderer.update_scene(data, camera="onboard", scene_option=option)
            frames.append(renderer.render())
    assert np.array_equal(*frames)


def test_renders_show_the_look_and_the_collision_option_the_collision_geoms():
    model, _ = _models(MODEL_L)
    data = mujoco.MjData(model)
    _pose(model, data, flip=True)
    camera = mujoco.MjvCamera()
    camera.lookat[:], camera.distance, camera.azimuth, camera.elevation = data.xpos[model.body("a").id], 0.6, 135, -25
    seen = {}
    with mujoco.Renderer(model, 240, 320) as renderer:
        renderer.enable_segmentation_rendering()
        for name, option in (("default", None), ("collision", collision_option())):
            renderer.update_scene(data, camera, scene_option=option)
            pixels = renderer.render()
            ids, kinds = pixels[..., 0], pixels[..., 1]
            geoms = ids[(kinds == mujoco.mjtObj.mjOBJ_GEOM) & (ids >= 0)]
            seen[name] = {int(model.geom_group[g]) for g in geoms if model.geom_bodyid[g] != 0}
    assert seen == {"default": {VISUAL_GROUP}, "collision": {COLLISION_GROUP}}
