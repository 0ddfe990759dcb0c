"""The Jacob's-ladder cable joint: two rolling circles whose pivot pair switches at the stacked pose.

Model: segment a is free; a light rigid link of length |AB| = r + R is hinged at one of a's interface
centres; b is hinged at the link's tip (at b's matching interface centre). A joint equality makes b's
hinge follow the link's angle (two equal circles rolling on each other: b turns twice as fast as the
link).

Which pair of ends the cables pivot about is the branch: +1 the rear pair (a's rear, b's front: b lies
behind a when flat), -1 the front pair (b lies in front). At the stacked pose both branches give b the
same pose. There, once b has landed (joint speed near zero), `CableJoint.settle` compares the joint's
acceleration away from the stack on both branches under the forces acting now (gravity, legs, contacts)
and moves the pivot to the other pair when that branch would move away faster - the passive switch of
the toy's cables. Nothing here reads the gait. The two branches meet only at the exact stack: a bend
delta away from it, b's pose lies about 4 e delta off the other branch (15.8 mm at 2.4 degrees for a
250 mm segment). So a switch happens only while that gap is below SNAP (the window scales with 1 / e),
and puts b on the other branch's rolling pose with its angle and turning rate: b moves by at most SNAP,
the constraint holds exactly after the switch, and only b's slow (landed) translation changes pivot.
The other branch is evaluated on a copy of the model that is kept on it (`alt_model`).
"""

import copy
import math

import mujoco

SNAP = 0.0005  # m: the largest gap between the two branches' poses of b that a switch may close
LANDED = 0.1  # rad/s: the link's speed below which b counts as landed
MARGIN = 0.5  # rad/s^2: the other branch must accelerate away by this much more
OPENING = 0.005  # rad/s: the joint moving away from the stack this fast has begun to open: decide now,
OPENED = 0.5  # rad/s: ...for a joint that began to open within the last step (a push that reached b
# mid-step opens it at 0.15 rad/s and 0.3 mm in one 5 ms step)
AT_REST = 0.02  # rad/s or m/s: every speed below this, with the commands unchanged, leaves the forces and
# so a look's verdict as they were (a look is one forward pass of the model on the other branch)
VOTES = 1  # ...on this many consecutive looks (one per gait tick): the first look after a push decides


class CableJoint:
    """Bookkeeping and the passive branch switch of the cable joint of one compiled model."""

    def __init__(self, model, end_offset, end_radius, prefix=""):
        self.model = model
        self.alt_model = copy.copy(model)  # always on the other branch: a look writes no model field
        self.mirrors = ()  # other robots' alt_models in the same world: they must see this joint's branch
        self.e, self.rho = end_offset, end_radius
        self.link = model.body(prefix + "cable_link").id
        self.b = model.body(prefix + "b").id
        self.j_hinge = model.joint(prefix + "cable_hinge").id
        self.j_b = model.joint(prefix + "b_hinge").id
        self.q = [int(model.jnt_qposadr[j]) for j in (self.j_hinge, self.j_b)]
        self.v = [int(model.jnt_dofadr[j]) for j in (self.j_hinge, self.j_b)]
        self._scratch = mujoco.MjData(self.alt_model)
        self.switches = 0
        self._votes = 0
        self._unchanged = None  # the commands under which a look at rest last kept the branch
        self.quiet = False  # the last look found b at rest on the stack under those commands: nothing to watch
        self.set_branch(1)

    def _write(self, m, s):
        m.body_pos[self.link] = (-s * self.e, 0.0, 0.0)
        m.body_ipos[self.link] = (-s * self.rho, 0.0, 0.0)
        m.jnt_axis[self.j_hinge] = (0.0, s, 0.0)
        m.body_pos[self.b] = (-s * (2 * self.rho + self.e), 0.0, 0.0)
        m.jnt_pos[self.j_b] = (s * self.e, 0.0, 0.0)
        m.jnt_axis[self.j_b] = (0.0, s, 0.0)

    def set_branch(self, s):
        """Write branch s (+1 rear pair, -1 front pair) into the model's frames and axes (-s into alt_model;
        s into the mirrors)."""
        self._write(self.model, s)
        self._write(self.alt_model, -s)
        for mirror in self.mirrors:
            self._write(mirror, s)
        self.branch = s

    # -- planar kinematics of b relative to a (x forward, z up, angle about +y) -----------------------

    def pose(self, s, q):
        """b's (x, z, angle) in a's frame for branch s and joint coordinates (link, b)."""
        ql, qb = q
        length = 2 * self.rho
        hx, hz = -s * self.e - s * length * math.cos(ql), length * math.sin(ql)
        th = s * (ql + qb)
        return hx - s * self.e * math.cos(th), hz + s * self.e * math.sin(th), th

    def state(self, data):
        """The joint's coordinates and speeds (link, b) in `data`."""
        return [float(data.qpos[i]) for i in self.q], [float(data.qvel[i]) for i in self.v]

    def _put(self, data, q, v):
        """Write joint coordinates and speeds (link, b) into `data` (inverse of `state`)."""
        for i in range(2):
            data.qpos[self.q[i]] = q[i]
            data.qvel[self.v[i]] = v[i]

    def mapped(self, data, s_new):
        """(qpos, qvel, gap): the rolling pose of branch s_new with b's present angle and turning rate, and
        how far (m) it puts b's centre from where it is."""
        (ql, qb), (vl, vb) = self.state(data)
        th = self.branch * (ql + qb)
        half = ((s_new * th) % (2 * math.pi)) / 2.0
        rate = self.branch * s_new * (vl + vb) / 2.0
        x, z, _ = self.pose(self.branch, (ql, qb))
        x_new, z_new, _ = self.pose(s_new, (half, half))
        return [half, half], [rate, rate], math.hypot(x_new - x, z_new - z)

    # -- the switch --------------------------------------------------------------------------------

    def near_stack(self, data, speed=LANDED):
        """True when b is stacked on a, slower than `speed` rad/s, so that the cable pair may change (a cheap
        first look: 4 e delta is the gap the other branch would leave, to first order)."""
        ql = float(data.qpos[self.q[0]])
        return 4 * self.e * abs(ql - math.pi / 2) < 2 * SNAP and abs(float(data.qvel[self.v[0]])) < speed

    def watch(self, data):
        """Between looks, while b rests stacked: decide at once if the joint begins to open (a push that
        reached b mid-tick). Returns whether b is still near the stack (worth watching the next step)."""
        if not self.near_stack(data, OPENED):
            return False
        if -float(data.qvel[self.v[0]]) > OPENING:
            self.settle(data, OPENED)
        return True

    def _away(self, data):
        """Acceleration of the joint away from the stack (towards this branch's flat pose), rad/s^2."""
        return -float(data.qacc[self.v[0]])

    def settle(self, data, speed=LANDED):
        """At the stacked pose (joint slower than `speed`), move the pivot to the other end pair if the
        forces say so; True if moved."""
        self.quiet = False
        if not self.near_stack(data, speed):
            self._votes, self._unchanged = 0, None
            return False
        at_rest = max(map(abs, data.qvel.tolist())) < AT_REST
        ctrl = data.ctrl.tolist()
        if at_rest and ctrl == self._unchanged:
            self.quiet = True
            return False
        q_new, v_new, gap = self.mapped(data, -self.branch)
        if gap > SNAP:
            self._votes, self._unchanged = 0, None
            return False
        alt = self._scratch
        alt.time = data.time
        alt.qpos[:] = data.qpos
        alt.qvel[:] = data.qvel
        alt.ctrl[:] = data.ctrl
        alt.act[:] = data.act
        alt.qacc_warmstart[:] = data.qacc_warmstart
        self._put(alt, q_new, v_new)
        mujoco.mj_forwardSkip(self.alt_model, alt, mujoco.mjtStage.mjSTAGE_NONE, 1)  # sensors not needed
        there = self._away(alt)
        self._votes = self._votes + 1 if there > max(self._away(data), 0.0) + MARGIN else 0
        if self._votes < VOTES:
            self._unchanged = ctrl if at_rest and not self._votes else None
            return False
        self._votes, self._unchanged = 0, None
        self._put(data, q_new, v_new)
        self.set_branch(-self.branch)
        self.switches += 1
        return True

    def error(self, data):
        """How far b is from the ideal rolling pose, m: the roll mismatch at b's far end."""
        q = data.qpos
        return (self.rho + self.e) * abs(float(q[self.q[1]]) - float(q[self.q[0]]))
