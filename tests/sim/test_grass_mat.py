"""The course's artificial-grass mat (sim.terrain MAT_BOX): a shell end landing deep in its soft pile stays
pushed up, out through the mat's top, never out through its underside and clamped against the floor plane
under it (issue 22: 4 of Model L's 10 drawn robots fell back twice at step 4 on the mat)."""

import mujoco
import numpy as np

from flipwalker import protocol
from flipwalker.design.params import MODEL_L
from flipwalker.experiments.harness import STEP, Conditions, Run, under


def test_a_drawn_robot_that_sank_through_the_thin_mat_now_walks_a_cycle_on_it():
    with under(Conditions(spread=True)):
        run = Run(MODEL_L, "course", 0)  # seed 0: its b landed 18.5 mm into the mat at step 2, centre past mid
    m, d = run.twin.model, run.twin.data
    mat = m.geom("grass").id
    seen = {"deepest": 0.0, "downward": 0.0}
    force = np.zeros(6)

    def hook(twin):
        for i in range(d.ncon):
            c = d.contact[i]
            if mat not in (c.geom1, c.geom2):
                continue
            up = c.frame[2] if c.geom1 == mat else -c.frame[2]  # the normal from the mat to the robot's geom
            seen["deepest"] = max(seen["deepest"], -c.dist)
            if up < 0:
                mujoco.mj_contactForce(m, d, i, force)
                seen["downward"] = max(seen["downward"], force[0])

    run.hook = hook
    outcomes = [run.command(STEP, timeout=30.0) for _ in range(4)]
    assert outcomes == [protocol.DONE] * 4  # step 4 fell back twice here with the 10 mm box
    assert seen["deepest"] > 0.012  # a landing still sinks past the pile's 10 mm: the case under test
    assert seen["downward"] == 0.0  # it was 1.2 kN, the floor plane pushing back as hard
