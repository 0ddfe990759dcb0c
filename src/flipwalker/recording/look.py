"""The robot's look for a viewer (Foxglove's /scene, Rerun's /scene/...): sim/visual.py's geoms, each a shape
fixed in the /tf frame it rides on, so that the viewer's 3D panel draws the real robot and /tf moves it.

A wheel's shapes ride on its segment's frame, at the wheel's rest angle: /tf has no frame for a spinning
wheel, and its tyre (a cylinder about its axle) looks the same at every angle; only its spokes stand still.
"""

from __future__ import annotations

FRAMES = ("a", "b", "a_legs", "b_legs")  # the /tf frames of the robot's bodies (frame_tree's)
KINDS = {"box": 6, "sphere": 2, "cylinder": 5}  # the viewer's primitives, by MuJoCo's mjtGeom number


def shapes(model) -> list:
    """(frame, kind, size m (the bounding box's full x, y, z), position m, quaternion wxyz, rgba) of every
    visual geom of `model`, in its frame (its body's, or the nearest ancestor's of FRAMES)."""
    from flipwalker.sim.visual import VISUAL_GROUP

    by_number = {number: kind for kind, number in KINDS.items()}
    out = []
    for g in range(model.ngeom):
        kind = by_number.get(int(model.geom_type[g]))
        if int(model.geom_group[g]) != VISUAL_GROUP or kind is None:
            continue
        frame, position, wxyz = _in_frame(model, int(model.geom_bodyid[g]), _floats(model.geom_pos[g]),
                                          _floats(model.geom_quat[g]))
        out.append((frame, kind, _extent(kind, model.geom_size[g]), position, wxyz, _colour(model, g)))
    return out


def _in_frame(model, body, position, wxyz):
    """A pose in `body`, carried out to the nearest body among FRAMES (its model pose: joints at rest)."""
    from flipwalker.recording.topics import multiply, rotate

    while model.body(body).name not in FRAMES:
        if body == 0:
            raise ValueError("a visual geom rides on no body of the robot's frames " + str(FRAMES))
        q = _floats(model.body_quat[body])
        position = tuple(p + r for p, r in zip(_floats(model.body_pos[body]), rotate(q, position)))
        wxyz, body = multiply(q, wxyz), int(model.body_parentid[body])
    return model.body(body).name, position, wxyz


def _extent(kind, size):
    """MuJoCo's half sizes (a box's three; a sphere's radius; a cylinder's radius and half length) as the
    full bounding box a viewer sizes a primitive by."""
    if kind == "box":
        return tuple(2.0 * float(v) for v in size[:3])
    radius = 2.0 * float(size[0])
    return (radius, radius, radius if kind == "sphere" else 2.0 * float(size[1]))


def _colour(model, g):
    """The geom's material colour (sim/visual.py's finishes), else its own."""
    material = int(model.geom_matid[g])
    return _floats(model.mat_rgba[material] if material >= 0 else model.geom_rgba[g])


def _floats(values):
    return tuple(float(v) for v in values)
