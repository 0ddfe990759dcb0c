"""Floor 3: the MuJoCo digital twin (model, contacts, cable joint, one robot's body, the physics that steps
them, the gait loop, power, terrains).

Rendering needs an OpenGL back end chosen before mujoco is imported: EGL (Mesa works without a GPU),
or OSMesa where EGL is missing; importing this package sets it. `Twin`, `World` and `SimulationError` load MuJoCo
when first asked for, so the terrains and the model generator can be read (the CLI's help lists them)
without it.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")


def __getattr__(name):
    if name == "Twin":
        from flipwalker.sim.twin import Twin

        return Twin
    if name in ("World", "SimulationError"):
        from flipwalker.sim import physics

        return getattr(physics, name)
    raise AttributeError("module 'flipwalker.sim' has no attribute %r" % (name,))


__all__ = ["SimulationError", "Twin", "World"]
