"""A Rerun recording (.rrd) of a run, for the Rerun viewer (`rerun run.rrd`): the topics of recording.topics
under the same names, as Rerun's archetypes, written by rerun-sdk.

Entity paths: a JSON topic's numbers below it (`/imu/a/acc` three series x, y, z; `/battery/voltage`), its
strings as text logged when they change (`/gait/phase`); `/legs` and `/legs/target` a series per segment;
`/commands` a text log; `/tf/a`, `/tf/a/a_legs`, `/tf/a/onboard`, ...: the frames of /tf as a transform tree
(the entity tree is the frame tree), but for the odometry's frame, `/odom`: beside its series `/odom/x`,
`/odom/y`, `/odom/yaw`, its pose `/odom/pose` (the MCAP's /odom) is a transform in it, which /tf's world ->
odom places over the twin (on a robot `/odom` is the root's frame); `/scene/a/box`, `/scene/a_legs/cylinder`, ...: the robot's look
(recording.look's shapes, as the MCAP's /scene), static, each in its frame; `/camera/onboard`: the JPEGs, under a pinhole at the `onboard` frame.
Two timelines: `time` (the stamp, as in the MCAP file) and `body_time` (the body's clock).

rr.log costs about 0.5 ms a call on a 2-core machine, and a tick has some twenty entities; so rows are kept
and sent as columns (send_columns) every FLUSH_FRAMES frames and at close: about 0.5 to 1 ms a tick, less
than the MCAP sink.
"""

from __future__ import annotations

import math
from pathlib import Path

from flipwalker.recording.channels import SEGMENTS, Frame
from flipwalker.recording.topics import CAMERA_FRAME, JOINT_TOPICS, ODOM_FRAME, frame_tree, json_payloads, odom_pose

FLUSH_FRAMES = 250  # frames kept before they are sent: 5 s of body time at the gait's 50 Hz
LEVELS = {"Info": "INFO", "Warning": "WARN", "Error": "ERROR"}  # Recorder.note's levels -> Rerun's
ROOT = "/tf"  # the entity of the world frame; a frame's entity is its parent's plus its name
ODOM = "/" + ODOM_FRAME  # the odometry's frame's entity: not under /tf, which only the twin has
IMAGE_PLANE = 0.05  # m: where the 3D view draws the camera's image, robot-sized (its default fits the scene)


class RerunLog:
    """Writes every Frame published to it into `path` (overwritten), on a recording stream of its own (two
    runs in one process never mix), onboard camera frames included."""

    camera = True  # it wants the onboard camera's JPEGs

    def __init__(self, path, metadata: dict | None = None):
        import rerun as rr

        from flipwalker.versions import versions

        self.path = Path(path)
        open(self.path, "wb").close()  # the OS's reason, now, for a file that cannot be written
        self._rr = rr
        self._stream = rr.RecordingStream(application_id="flipwalker")
        self._stream.save(str(self.path))
        for name, values in (("flipwalker", metadata or {}), ("versions", versions())):
            if values:
                self._stream.send_property(name, rr.AnyValues(**{k: str(v) for k, v in values.items()}))
        self._rows = {}  # entity -> (kind, [stamp ns], [body time ns], [value])
        self._last_text = {}  # entity -> the string last logged there (text is logged when it changes)
        self._scene_logged = False  # the static scene and pinhole: with the first twin frame
        self._frames = 0

    def publish(self, frame: Frame) -> None:
        row = (frame.stamp_ns, round(frame.time * 1e9))
        for topic, payload in json_payloads(frame).items():
            for key, value in payload.items():
                self._field(row, f"{topic}/{key}", value)
        if frame.odom:
            for key, value in frame.odom.items():
                self._field(row, "/odom/" + key, value)
            position, (w, x, y, z) = odom_pose(frame.odom)
            self._add(row, ODOM + "/pose", "transform", (position, (x, y, z, w)))
        for topic, field in JOINT_TOPICS:
            self._add(row, topic, "scalars", tuple(getattr(frame, field)[s] for s in SEGMENTS), SEGMENTS)
        for level, text in frame.events:
            self._add(row, "/commands", "text", (text, LEVELS[level]))
        if frame.truth is not None:
            self._truth(row, frame.truth)
        if frame.jpeg is not None:
            self._add(row, "/camera/onboard", "image", frame.jpeg)
        self._frames += 1
        if self._frames % FLUSH_FRAMES == 0:
            self._send()

    def _field(self, row, entity, value):
        """A JSON field: a group of numbers (several series), a number, or a string (text when it changes)."""
        if isinstance(value, dict):
            self._add(row, entity, "scalars", tuple(float(v) for v in value.values()), tuple(value))
        elif isinstance(value, (int, float)):
            self._add(row, entity, "scalars", (float(value),))
        else:
            text = "none" if value is None else str(value)
            if self._last_text.get(entity) != text:
                self._last_text[entity] = text
                self._add(row, entity, "text", (text, "INFO"))

    def _truth(self, row, truth):
        """/tf's frames each tick; the first time, the static scene in them and the camera's pinhole."""
        frames = frame_tree(truth)
        parents = {child: parent for parent, child, _, _ in frames}
        for _, child, position, (w, x, y, z) in frames:
            self._add(row, _frame_entity(child, parents), "transform", (tuple(position), (x, y, z, w)))
        if not self._scene_logged:
            self._scene_logged = True
            self._scene(truth, parents)

    def _scene(self, truth, parents):
        """The robot's look (the MCAP's /scene): in each of its frames one entity a kind of shape, fixed there
        (the transforms move them), and the onboard camera's pinhole at its optical frame."""
        rr, log = self._rr, self._stream.log
        groups = {}
        for frame, kind, size, position, (w, x, y, z), rgba in truth["shapes"]:
            group = groups.setdefault((frame, kind), {"size": [], "centers": [], "quaternions": [], "colors": []})
            for key, value in zip(group, (size, position, (x, y, z, w), rgba)):
                group[key].append(value)
        for (frame, kind), g in groups.items():
            log(f"/scene/{frame}/{kind}", rr.CoordinateFrame("tf#" + _frame_entity(frame, parents)),
                _shapes(rr, kind, g), static=True)
        from flipwalker.recording import CAMERA_SIZE

        width, height = CAMERA_SIZE
        focal = height / 2.0 / math.tan(truth["camera_fovy"] / 2.0)  # px; square pixels
        log("/camera/onboard", rr.Pinhole(focal_length=focal, resolution=[width, height],
                                          parent_frame="tf#" + _frame_entity(CAMERA_FRAME, parents),
                                          camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=IMAGE_PLANE),
            static=True)
        log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)  # MuJoCo's world: z up

    def _add(self, row, entity, kind, value, names=None):
        rows = self._rows.get(entity)
        if rows is None:
            rows = self._rows[entity] = (kind, [], [], [])
            if names is not None and len(names) > 1:
                self._stream.log(entity, self._rr.SeriesLines(names=list(names)), static=True)
        rows[1].append(row[0])
        rows[2].append(row[1])
        rows[3].append(value)

    def _send(self):
        """Every entity's kept rows, as one send_columns each."""
        import numpy as np

        rr = self._rr
        for entity, (kind, stamps, body, values) in self._rows.items():
            if not values:
                continue
            times = [rr.TimeColumn("time", timestamp=np.asarray(stamps, dtype="datetime64[ns]")),
                     rr.TimeColumn("body_time", duration=np.asarray(body, dtype="timedelta64[ns]"))]
            self._stream.send_columns(entity, indexes=times, columns=_columns(rr, np, kind, values))
            stamps.clear()
            body.clear()
            values.clear()

    def close(self) -> None:
        """Send what is kept and finish the file (its footer: an index for the viewer and the readers)."""
        self._send()
        self._stream.flush()
        self._stream.disconnect()


def _shapes(rr, kind, g):
    """Rerun's archetype for shapes of one kind (look.shapes' full sizes; a cylinder's axis is its z)."""
    common = {"centers": g["centers"], "quaternions": g["quaternions"], "colors": g["colors"], "fill_mode": "solid"}
    half = [[v / 2.0 for v in size] for size in g["size"]]
    if kind == "box":
        return rr.Boxes3D(half_sizes=half, **common)
    if kind == "sphere":
        return rr.Ellipsoids3D(half_sizes=half, **common)
    return rr.Cylinders3D(lengths=[size[2] for size in g["size"]], radii=[h[0] for h in half], **common)


def _frame_entity(frame: str, parents: dict) -> str:
    """The entity of a /tf frame: world is ROOT, odom ODOM, the others their parent's entity plus their name."""
    if frame == "world":
        return ROOT
    if frame == ODOM_FRAME:
        return ODOM
    return _frame_entity(parents[frame], parents) + "/" + frame


def _columns(rr, np, kind, values):
    """One entity's rows as Rerun's columns."""
    if kind == "scalars":
        array = np.asarray(values, dtype=float)
        return rr.Scalars.columns(scalars=array.ravel()).partition(np.full(len(array), array.shape[1]))
    if kind == "transform":
        return rr.Transform3D.columns(translation=np.asarray([v[0] for v in values], dtype=float),
                                      quaternion=np.asarray([v[1] for v in values], dtype=float))
    if kind == "text":
        return rr.TextLog.columns(text=[v[0] for v in values], level=[v[1] for v in values])
    return rr.EncodedImage.columns(blob=values, media_type=["image/jpeg"] * len(values))


__all__ = ["RerunLog"]
