"""The Foxglove topics a Frame becomes, on one foxglove.Context: the same for an MCAP file and a live server.

Foxglove's well-known schemas where one fits (JointStates for the legs, Log for the commands, PoseInFrame for
the odometry, SceneUpdate, FrameTransforms, CompressedImage); JSON with a JSON Schema where none does (IMU,
wheels, battery, gait). The odometry's pose is in frame ODOM_FRAME, where it started (REP 105's name for a
dead-reckoned frame that drifts); over the twin /tf places that frame in the world where the twin's truth
had the robot then, so a 3D view draws the belief beside the truth.
SI units: m, rad, rad/s, m/s^2, V, A, W. The twin-only topics (scene, tf, camera) appear with their
first message, so a robot's recording has none of them. The Rerun sink (rerun_log) logs the same topics from
json_payloads, JOINT_TOPICS and frame_tree.
"""

from __future__ import annotations

import math

from flipwalker.recording.channels import SEGMENTS, WHEELS, Frame

SCENE_PERIOD_NS = 1_000_000_000  # /scene's period: the robot's look, frame-locked, changes only with /tf


def _vector(unit, *axes):
    return {"type": "object", "description": unit,
            "properties": {a: {"type": "number"} for a in axes}, "required": list(axes)}


_NUMBER = {"type": "number"}
_LABEL = {"type": ["string", "null"]}
JSON_TOPICS = {
    "/imu/a": {"title": "flipwalker.Imu", "type": "object", "properties": {
        "acc": _vector("specific force, m/s^2, segment frame", "x", "y", "z"),
        "gyro": _vector("angular rate, rad/s, segment frame", "x", "y", "z")}},
    "/wheels": {"title": "flipwalker.Wheels", "type": "object", "properties": {
        "duty": _vector("motor duty in [-1, 1]", *WHEELS), "speed": _vector("wheel speed, rad/s", *WHEELS)}},
    "/battery": {"title": "flipwalker.Battery", "type": "object", "properties": {
        "voltage": _NUMBER, "current": _NUMBER, "power": _NUMBER}, "description": "cell V, A, W (INA226)"},
    "/gait": {"title": "flipwalker.Gait", "type": "object", "properties": {
        "phase": {"type": "string"}, "pose": {"type": "string"}, "top": _LABEL, "lead": _LABEL,
        "progress": _NUMBER, "flips_ok": {"type": "integer"}, "flips_failed": {"type": "integer"}}},
}
JSON_TOPICS["/imu/b"] = JSON_TOPICS["/imu/a"]
WELL_KNOWN = {"/legs": "JointStates", "/legs/target": "JointStates", "/commands": "Log", "/odom": "PoseInFrame",
              "/scene": "SceneUpdate", "/tf": "FrameTransforms", "/camera/onboard": "CompressedImage"}
TOPICS = sorted([*JSON_TOPICS, *WELL_KNOWN])
"""Every topic a twin's recording carries."""
TWIN_ONLY = ("/scene", "/tf", "/camera/onboard")
CAMERA_FRAME = "onboard"
ODOM_FRAME = "odom"  # the odometry's frame: x forward, y left of where it started, z up
JOINT_TOPICS = (("/legs", "legs"), ("/legs/target", "targets"))
"""(topic, the Frame's field): leg angles by segment, rad."""


def _xyz(values, names=("x", "y", "z")):
    return dict(zip(names, values))


def _finite(payload):
    """A JSON topic's payload with every non-finite number as null (JSON has no NaN: a robot's recording
    has NaN where its telemetry is silent)."""
    if isinstance(payload, dict):
        return {k: _finite(v) for k, v in payload.items()}
    return payload if not isinstance(payload, float) or math.isfinite(payload) else None


class Topics:
    """The channels of `context`; `log(frame)` writes one Frame to all of them at frame.stamp_ns."""

    def __init__(self, context):
        import foxglove
        from foxglove import channels

        self._context, self._channels = context, channels
        self._json = {t: foxglove.Channel(t, schema=s, context=context) for t, s in JSON_TOPICS.items()}
        self._typed = {}
        self._scene_due = None  # ns: the next /scene (the look is fixed: once a second, for who joins late)
        for topic in WELL_KNOWN:
            if topic not in TWIN_ONLY:
                self._channel(topic)

    def _channel(self, topic):
        channel = self._typed.get(topic)
        if channel is None:
            kind = getattr(self._channels, WELL_KNOWN[topic] + "Channel")
            channel = self._typed[topic] = kind(topic, context=self._context)
        return channel

    def log(self, frame: Frame) -> None:
        from foxglove import messages as m

        t = frame.stamp_ns
        stamp = m.Timestamp(t // 1_000_000_000, t % 1_000_000_000)
        for topic, payload in json_payloads(frame).items():
            self._json[topic].log(_finite(payload), log_time=t)
        for topic, field in JOINT_TOPICS:
            angles = getattr(frame, field)
            joints = [m.JointState(name=s, position=angles[s]) for s in SEGMENTS]
            self._channel(topic).log(m.JointStates(timestamp=stamp, joints=joints), log_time=t)
        if frame.odom:
            pose = _pose(m, *odom_pose(frame.odom))
            self._channel("/odom").log(m.PoseInFrame(timestamp=stamp, frame_id=ODOM_FRAME, pose=pose), log_time=t)
        for level, text in frame.events:
            self._channel("/commands").log(m.Log(timestamp=stamp, level=getattr(m.LogLevel, level), message=text,
                                                 name="gait"), log_time=t)
        if frame.truth is not None:
            if self._scene_due is None or t >= self._scene_due:
                self._channel("/scene").log(_scene(m, stamp, frame.truth), log_time=t)
                self._scene_due = t + SCENE_PERIOD_NS
            self._channel("/tf").log(_transforms(m, stamp, frame.truth), log_time=t)
        if frame.jpeg is not None:
            self._channel("/camera/onboard").log(m.CompressedImage(timestamp=stamp, frame_id=CAMERA_FRAME,
                                                                   data=frame.jpeg, format="jpeg"), log_time=t)


def json_payloads(frame: Frame) -> dict:
    """topic -> payload of each JSON topic of this frame (JSON_TOPICS' fields), NaN kept: Topics writes it
    as null, Rerun plots a gap. /gait only with a gait."""
    out = {"/imu/" + s: {"acc": _xyz(frame.imu[s][0]), "gyro": _xyz(frame.imu[s][1])} for s in SEGMENTS}
    out["/wheels"] = {"duty": _xyz(frame.duties, WHEELS), "speed": _xyz(frame.wheel_speeds, WHEELS)}
    volts, amps = frame.battery
    out["/battery"] = {"voltage": volts, "current": amps, "power": volts * amps}
    if frame.gait:
        out["/gait"] = dict(frame.gait)
    return out


def odom_pose(odom: dict) -> tuple:
    """(position m, quaternion wxyz) in ODOM_FRAME of the odometry's pose {x, y, yaw} (a Frame's odom)."""
    half = 0.5 * odom["yaw"]
    return (odom["x"], odom["y"], 0.0), (math.cos(half), 0.0, 0.0, math.sin(half))


def frame_tree(truth) -> list:
    """(parent, child, position m, quaternion wxyz) of every frame on /tf: world -> a, world -> b, each
    segment -> its legs (the servo's turn), the camera's body -> the camera's optical frame (CAMERA_FRAME,
    the images' frame_id: Foxglove places them by it), and with a gait world -> ODOM_FRAME (Truth's "odom")."""
    out = [("world", ODOM_FRAME, *truth["odom"])] if "odom" in truth else []
    for s in SEGMENTS:
        (p, q), (lp, lq) = truth["poses"][s], truth["leg_poses"][s]
        out.append(("world", s, p, q))
        out.append((s, s + "_legs", *_relative(p, q, lp, lq)))
    body, position, wxyz = truth["camera"]
    out.append((body, CAMERA_FRAME, position, wxyz))
    return out


def _pose(m, position, wxyz):
    w, x, y, z = wxyz
    return m.Pose(position=m.Vector3(**_xyz(position)), orientation=m.Quaternion(x=x, y=y, z=z, w=w))


def _scene(m, stamp, truth):
    """The robot's look: one entity per /tf frame of it, its shapes fixed there (frame-locked: /tf moves
    them), so Foxglove's 3D panel draws the real robot where the twin has it."""
    prims = {"box": (m.CubePrimitive, "cubes", {}), "sphere": (m.SpherePrimitive, "spheres", {}),
             "cylinder": (m.CylinderPrimitive, "cylinders", {"bottom_scale": 1.0, "top_scale": 1.0})}
    entities = {}
    for frame, kind, size, position, wxyz, rgba in truth["shapes"]:
        make, field, extra = prims[kind]
        shape = make(pose=_pose(m, position, wxyz), size=m.Vector3(**_xyz(size)), color=m.Color(**_xyz(rgba, "rgba")),
                     **extra)
        entities.setdefault(frame, {"cubes": [], "spheres": [], "cylinders": []})[field].append(shape)
    return m.SceneUpdate(entities=[m.SceneEntity(timestamp=stamp, frame_id=frame, id="robot " + frame, frame_locked=True,
                                                 **kinds) for frame, kinds in entities.items()])


def _transforms(m, stamp, truth):
    """/tf: frame_tree's frames."""
    return m.FrameTransforms(transforms=[_transform(m, stamp, *frame) for frame in frame_tree(truth)])


def _transform(m, stamp, parent, child, position, wxyz):
    w, x, y, z = wxyz
    return m.FrameTransform(timestamp=stamp, parent_frame_id=parent, child_frame_id=child,
                            translation=m.Vector3(**_xyz(position)), rotation=m.Quaternion(x=x, y=y, z=z, w=w))


def _relative(p, q, child_p, child_q):
    """The child's pose in the parent's frame, both given in the world (quaternions wxyz)."""
    inverse = (q[0], -q[1], -q[2], -q[3])
    offset = rotate(inverse, tuple(c - a for c, a in zip(child_p, p)))
    return offset, multiply(inverse, child_q)


def multiply(a, b):
    """The quaternion product a b (wxyz)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def rotate(q, v):
    """Vector v turned by the unit quaternion q (wxyz)."""
    w, x, y, z = multiply(multiply(q, (0.0, *v)), (q[0], -q[1], -q[2], -q[3]))
    return (x, y, z)
