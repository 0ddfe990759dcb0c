"""What is logged each gait tick: one Frame of what the robot sensed and was told, and, for the twin, what
was true.

The gait talks to its body through a `Tap`, which passes every call on and keeps what passed: the IMU
readings the gait got (the twin draws fresh noise on every read, so a logger that read the IMU again would
change the walk it logs), the leg targets and the wheel duties it set. `sample` turns the tap, the
sequencer and (for the twin) the MuJoCo state into a Frame. SI units throughout; `SCALARS` names every
number of a Frame once, for CSV and for anyone who wants a flat row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flipwalker.gait.body import Body

SEGMENTS = ("a", "b")
WHEELS = ("left", "right")


class Tap(Body):
    """A Body that passes every call to `body` and remembers the last IMU reading of each segment, the leg
    targets and the wheel duties (the ones the body accepted: a refused command changes nothing)."""

    def __init__(self, body):
        self.body = body
        self.leg_limit = body.leg_limit
        self.sensed = {s: None for s in SEGMENTS}  # segment -> (acc, gyro) last read, or None
        self.targets = {s: 0.0 for s in SEGMENTS}  # rad; both bodies start with their legs folded
        self.duties = (0.0, 0.0)

    def now(self):
        return self.body.now()

    def set_leg(self, segment, angle):
        self.body.set_leg(segment, angle)
        self.targets[segment] = float(angle)

    def leg_angle(self, segment):
        return self.body.leg_angle(segment)

    def set_wheels(self, left, right):
        self.body.set_wheels(left, right)
        self.duties = (float(left), float(right))

    def wheel_speeds(self):
        return self.body.wheel_speeds()

    def imu(self, segment):
        reading = self.body.imu(segment)
        self.sensed[segment] = reading
        return reading

    def battery(self):
        return self.body.battery()


@dataclass
class Frame:
    """One gait tick. Times s (stamp_ns: ns since the Unix epoch), angles rad, rates rad/s, m/s^2, V, A."""

    time: float  # body time
    stamp_ns: int  # when, for Foxglove: the recording's start plus the body time
    imu: dict  # segment -> ((ax, ay, az), (gx, gy, gz)) as the gait sensed them, segment frame
    legs: dict  # segment -> leg angle as the body reports it (the robot and the twin: the open-loop estimate)
    targets: dict  # segment -> commanded leg angle
    duties: tuple  # (left, right) wheel duty in [-1, 1]
    wheel_speeds: tuple  # (left, right)
    battery: tuple  # (volts, amps) as the INA226 reads them
    gait: dict  # phase, pose, top, lead, progress (0..1), flips_ok, flips_failed; empty without a gait
    events: list  # (level, text) of the commands given and their outcomes since the last frame
    truth: dict | None = None  # twin only, see Truth.sample
    jpeg: bytes | None = None  # the onboard camera, when one was taken this tick
    odom: dict | None = None  # the gait's dead-reckoned pose (gait.odometry: x, y m, yaw rad), with a gait


def gait_state(sequencer) -> dict:
    """The gait's phase, its configuration estimate and its flip counts, or {} without a sequencer."""
    if sequencer is None:
        return {}
    return {"phase": sequencer.phase, **sequencer.config, "flips_ok": sequencer.flips_ok,
            "flips_failed": sequencer.flips_failed}


def sample(tap: Tap, stamp_ns: int, sequencer=None, events=(), truth=None, jpeg=None) -> Frame:
    """The Frame of now. IMU readings are the gait's last ones; a segment it never read is read here."""
    imu = {s: tap.sensed[s] or tap.imu(s) for s in SEGMENTS}
    return Frame(time=tap.now(), stamp_ns=stamp_ns, imu=imu, legs={s: tap.leg_angle(s) for s in SEGMENTS},
                 targets=dict(tap.targets), duties=tap.duties, wheel_speeds=tuple(tap.wheel_speeds()),
                 battery=tuple(tap.battery()), gait=gait_state(sequencer), events=list(events), truth=truth,
                 jpeg=jpeg, odom=None if sequencer is None else sequencer.odometry.pose())


class Truth:
    """What the twin knows and the robot does not: both segments' poses and the legs' bodies, in the world;
    the robot's look (recording.look's shapes), fixed in those bodies."""

    def __init__(self, twin):
        from flipwalker.recording.look import shapes

        self.twin = twin
        self.shapes = shapes(twin.model)
        self._legs = {s: twin.model.body(s + "_legs").id for s in SEGMENTS}
        self.camera = camera_mount(twin.model, "onboard")
        self.camera_fovy = math.radians(float(twin.model.cam_fovy[twin.model.camera("onboard").id]))  # vertical
        self._odometry = self._origin = None  # the odometry last seen, and its origin (odom_origin)

    def sample(self, sequencer=None) -> dict:
        """{"poses": segment -> (position m, quaternion wxyz), "leg_poses": segment -> the legs' body (position,
        quaternion wxyz)}, both in the world frame, "shapes": look.shapes (fixed), "camera": camera_mount's
        (fixed) and "camera_fovy": its vertical field of view, rad (a viewer's pinhole needs it); with a
        `sequencer`, "odom": its odometry's origin in the world (odom_origin, taken when this Truth first saw
        that odometry: a new Sequencer's, at a run's start and at each reset of the served twin)."""
        d = self.twin.data
        poses, leg_poses = {}, {}
        for s in SEGMENTS:
            poses[s] = self.twin.segment_pose(s)
            b = self._legs[s]
            leg_poses[s] = (tuple(d.xpos[b].tolist()), tuple(d.xquat[b].tolist()))
        out = {"poses": poses, "leg_poses": leg_poses, "shapes": self.shapes, "camera": self.camera,
               "camera_fovy": self.camera_fovy}
        if sequencer is not None:
            if self._odometry is not sequencer.odometry:
                self._odometry, self._origin = sequencer.odometry, odom_origin(poses)
            out["odom"] = self._origin
        return out


def odom_origin(poses) -> tuple:
    """(position m, quaternion wxyz) in the world of where gait/odometry.py starts, from the segments' true
    poses then: the pair's middle, turned about the vertical to segment a's heading (x forward, y left)."""
    (pa, (w, x, y, z)), (pb, _) = poses["a"], poses["b"]
    yaw = math.atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))
    return tuple(0.5 * (u + v) for u, v in zip(pa, pb)), (math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0))


def in_odom(origin, poses) -> tuple:
    """(x, y) m of the pair's middle now (the segments' true poses) in the odometry's frame at `origin`."""
    (ox, oy, _), (w, _, _, z) = origin
    (pa, _), (pb, _) = poses["a"], poses["b"]
    dx, dy = 0.5 * (pa[0] + pb[0]) - ox, 0.5 * (pa[1] + pb[1]) - oy
    c, s = 1.0 - 2.0 * z * z, 2.0 * w * z  # cos, sin of the origin's yaw
    return c * dx + s * dy, c * dy - s * dx


OPTICAL = (0.0, 1.0, 0.0, 0.0)  # wxyz: half a turn about x, from MuJoCo's camera axes (looks along -z, y up)
# to the optical frame images are placed by in Foxglove (and ROS): looks along +z, x right, y down


def camera_mount(model, name: str) -> tuple:
    """(the body it is fixed to, position m, quaternion wxyz) of camera `name`'s optical frame in that body."""
    from flipwalker.recording.topics import multiply

    camera = model.camera(name)
    body = model.body(int(model.cam_bodyid[camera.id])).name
    return body, tuple(float(v) for v in model.cam_pos[camera.id]), multiply(
        tuple(float(v) for v in model.cam_quat[camera.id]), OPTICAL)


def _truth_position(frame, segment, axis):
    if frame.truth is None:
        return math.nan
    return frame.truth["poses"][segment][0][axis]


def _scalars():
    """(column, getter) for every scalar of a Frame, SI units in the names."""
    cols = [("time_s", lambda f: f.time)]
    for s in SEGMENTS:
        for k, axis in enumerate("xyz"):
            cols.append((f"imu_{s}_acc_{axis}_m_s2", lambda f, s=s, k=k: f.imu[s][0][k]))
        for k, axis in enumerate("xyz"):
            cols.append((f"imu_{s}_gyro_{axis}_rad_s", lambda f, s=s, k=k: f.imu[s][1][k]))
    for s in SEGMENTS:
        cols.append((f"leg_{s}_rad", lambda f, s=s: f.legs[s]))
        cols.append((f"leg_{s}_target_rad", lambda f, s=s: f.targets[s]))
    for k, w in enumerate(WHEELS):
        cols.append((f"wheel_{w}_duty", lambda f, k=k: f.duties[k]))
        cols.append((f"wheel_{w}_rad_s", lambda f, k=k: f.wheel_speeds[k]))
    cols += [("battery_v", lambda f: f.battery[0]), ("battery_a", lambda f: f.battery[1]),
             ("battery_w", lambda f: f.battery[0] * f.battery[1])]
    for key in ("phase", "pose", "top", "lead", "progress", "flips_ok", "flips_failed"):
        cols.append((f"gait_{key}", lambda f, key=key: f.gait.get(key)))
    for s in SEGMENTS:
        for k, axis in enumerate("xyz"):
            cols.append((f"true_{s}_{axis}_m", lambda f, s=s, k=k: _truth_position(f, s, k)))
    cols.append(("events", lambda f: "; ".join(text for _, text in f.events)))
    return cols


SCALARS = _scalars()
"""(column name, getter(frame)) for every scalar channel: one CSV column each, in this order."""
