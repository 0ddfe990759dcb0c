"""The Jacob's-ladder cable joint: two rolling circles whose pivot pair switches at the stacked pose.

Model: segment a is free; a light rigid link of length |AB| = r + R is hinged at one of a's interface
centres; b is hinged at the link's tip (at b's matching interface centre). A joint equality makes b's
hinge follow the link's angle (two equal circles rolling on each other: b turns twice as fast as the
link). The planar kinematics below carry the link's stretch as a third coordinate so that any pose of b
can be written in either branch's terms; the model holds it at zero.

Which pair of ends the cables pivot about is the branch: +1 the rear pair (a's rear, b's front: b lies
behind a when flat), -1 the front pair (b lies in front). At the stacked pose both branches give b the
same pose. There, once b has landed (joint speed near zero), `CableJoint.settle` compares the joint's
acceleration away from the stack on both branches under the forces acting now (gravity, legs, contacts)
and moves the pivot to the other pair when that branch would move away faster - the passive switch of
the toy's cables. Nothing here reads the gait. The two branches meet only at the exact stack: a bend
delta away from it, b's pose lies about 4 e delta off the other branch (15.8 mm at 2.4 degrees for a
250 mm segment). So a switch waits until that gap is below SNAP (the window scales with 1 / e), then
maps b's motion onto the other branch and projects it onto that branch's rolling constraint: b moves
by at most SNAP, its velocity is mapped exactly, the constraint holds exactly after the switch.
"""

import math

import mujoco

SNAP = 0.0002  # m: the largest gap between the two branches' poses of b that a switch may close
LANDED = 0.1  # rad/s: the link's speed below which b counts as landed
MARGIN = 0.5  # rad/s^2: the other branch must accelerate away by this much more
VOTES = 1  # ...on this many consecutive looks (one per gait tick): the first look after a push decides


class CableJoint:
    """Bookkeeping and the passive branch switch of the cable joint of one compiled model."""

    def __init__(self, model, end_offset, end_radius):
        self.model = model
        self.e, self.rho = end_offset, end_radius
        self.link = model.body("cable_link").id
        self.b = model.body("b").id
        self.j_hinge = model.joint("cable_hinge").id
        self.j_b = model.joint("b_hinge").id
        self.q = [int(model.jnt_qposadr[j]) for j in (self.j_hinge, self.j_b)]
        self.v = [int(model.jnt_dofadr[j]) for j in (self.j_hinge, self.j_b)]
        self._scratch = mujoco.MjData(model)
        self.switches = 0
        self._votes = 0
        self.branch = 1
        self.set_branch(1)

    def set_branch(self, s):
        """Write branch s (+1 rear pair, -1 front pair) into the model's frames and axes."""
        m, e, rho = self.model, self.e, self.rho
        m.body_pos[self.link] = (-s * e, 0.0, 0.0)
        m.body_ipos[self.link] = (-s * rho, 0.0, 0.0)
        m.jnt_axis[self.j_hinge] = (0.0, s, 0.0)
        m.body_pos[self.b] = (-s * (2 * rho + e), 0.0, 0.0)
        m.jnt_pos[self.j_b] = (s * e, 0.0, 0.0)
        m.jnt_axis[self.j_b] = (0.0, s, 0.0)
        self.branch = s

    # -- planar kinematics of b relative to a (x forward, z up, angle about +y) -----------------------

    def pose(self, s, q):
        """b's (x, z, angle) in a's frame for branch s and joint coordinates (link, slide, b)."""
        ql, sl, qb = q
        length = 2 * self.rho + sl
        hx, hz = -s * self.e - s * length * math.cos(ql), length * math.sin(ql)
        th = s * (ql + qb)
        return hx - s * self.e * math.cos(th), hz + s * self.e * math.sin(th), th

    def coords(self, s, pose):
        """Joint coordinates of branch s that put b exactly at `pose` (inverse of `pose`)."""
        x, z, th = pose
        qsum = (s * th) % (2 * math.pi)
        hx, hz = x + s * self.e * math.cos(th), z - s * self.e * math.sin(th)
        vx, vz = hx + s * self.e, hz
        length = math.hypot(vx, vz)
        ql = math.atan2(vz, -s * vx)
        return ql, length - 2 * self.rho, qsum - ql

    def state(self, data):
        """The joint's coordinates and speeds (link, slide, b) in `data`; the rigid link's slide is 0."""
        (ql, qb), (vl, vb) = ([float(data.qpos[i]) for i in self.q], [float(data.qvel[i]) for i in self.v])
        return [ql, 0.0, qb], [vl, 0.0, vb]

    def _put(self, data, q, v):
        """Write joint coordinates and speeds (link, slide 0, b) into `data` (inverse of `state`)."""
        for i, k in ((0, 0), (1, 2)):
            data.qpos[self.q[i]] = q[k]
            data.qvel[self.v[i]] = v[k]

    def mapped(self, data, s_new):
        """(qpos, qvel) of the joint on branch s_new for the present motion of b (exact, no jump)."""
        q, v = self.state(data)
        p = self.pose(self.branch, q)
        q_new = self.coords(s_new, p)
        h = 1e-6
        p2 = self.pose(self.branch, [qi + h * vi for qi, vi in zip(q, v)])
        q2 = self.coords(s_new, p2)
        return q_new, [(b - a) / h for a, b in zip(q_new, q2)]

    # -- the switch --------------------------------------------------------------------------------

    def near_stack(self, data):
        """True when b is stacked on a, slow enough that the cable pair may change (a cheap first look:
        4 e delta is the gap the other branch would leave, to first order)."""
        ql = float(data.qpos[self.q[0]])
        return 4 * self.e * abs(ql - math.pi / 2) < 2 * SNAP and abs(float(data.qvel[self.v[0]])) < LANDED

    def gap(self, q):
        """How far joint coordinates (link, slide, b) are off their branch's rolling pose, m."""
        ql, sl, qb = q
        return abs(sl) + (self.rho + self.e) * abs(qb - ql)

    @staticmethod
    def projected(q, v):
        """The nearest coordinates on the rolling constraint (slide 0, b's hinge = link) that keep b's
        angle (link + b), and the speeds with the constraint's velocity (slide 0, equal rates)."""
        ql, qb = 0.5 * (q[0] + q[2]), 0.5 * (q[0] + q[2])
        vl = 0.5 * (v[0] + v[2])
        return [ql, 0.0, qb], [vl, 0.0, vl]

    def _away(self, data):
        """Acceleration of the joint away from the stack (towards this branch's flat pose), rad/s^2."""
        return -float(data.qacc[self.v[0]])

    def settle(self, data):
        """At the stacked pose, move the pivot to the other end pair if the forces say so; True if moved."""
        if not self.near_stack(data):
            self._votes = 0
            return False
        m, alt, s = self.model, self._scratch, self.branch
        q_new, v_new = self.mapped(data, -s)
        if self.gap(q_new) > SNAP:
            self._votes = 0
            return False
        q_new, v_new = self.projected(q_new, v_new)
        here = self._away(data)
        alt.time = data.time
        alt.qpos[:] = data.qpos
        alt.qvel[:] = data.qvel
        alt.ctrl[:] = data.ctrl
        alt.act[:] = data.act
        alt.qacc_warmstart[:] = data.qacc_warmstart
        self._put(alt, q_new, v_new)
        self.set_branch(-s)
        mujoco.mj_forwardSkip(m, alt, mujoco.mjtStage.mjSTAGE_NONE, 1)  # sensors not needed
        there = self._away(alt)
        self._votes = self._votes + 1 if there > max(here, 0.0) + MARGIN else 0
        if self._votes >= VOTES:
            self._votes = 0
            self._put(data, q_new, v_new)
            self.switches += 1
            return True
        self.set_branch(s)
        return False

    def error(self, data):
        """How far b is from the ideal rolling pose, m: the roll mismatch at b's far end."""
        return self.gap(self.state(data)[0])

