"""/odom as Foxglove's PoseInFrame in frame `odom`, and /tf's world -> odom where the twin's truth had the robot
when the odometry began: two steps recorded to MCAP and Rerun at once, against every Frame's odometry, the
sequencer's own pose at the end and experiments.goto.StartFrame (the goto runs' own start frame)."""

import math

import pytest

from flipwalker import experiments
from flipwalker.design.params import MODEL_L
from flipwalker.experiments.goto import StartFrame
from flipwalker.recording import Recorder
from flipwalker.recording.mcap_log import McapLog
from flipwalker.recording.rerun_log import RerunLog
from mcap_read import read_mcap
from test_rerun_log import read_rrd

STEPS = 2


class Kept:
    """A sink that keeps every Frame's odometry."""

    camera = False

    def __init__(self):
        self.odom = []

    def publish(self, frame):
        self.odom.append(frame.odom)

    def close(self):
        pass


def yaw(q):
    return 2.0 * math.atan2(q.z, q.w)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("odom")
    kept = Kept()
    recorder = Recorder([McapLog(folder / "run.mcap"), RerunLog(folder / "run.rrd"), kept], camera_hz=0)
    run = experiments.Run(MODEL_L, seed=0, recorder=recorder)
    start = StartFrame(run.twin)
    try:
        outcomes = [run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) for _ in range(STEPS)]
    finally:
        recorder.close()
    _, _, decoded, _ = read_mcap(folder / "run.mcap")
    return {"run": run, "start": start, "outcomes": outcomes, "kept": kept.odom, "decoded": decoded,
            "entities": read_rrd(folder / "run.rrd")[0]}


def test_every_odom_pose_is_the_frames_odometry_in_its_frame(recorded):
    poses, kept = recorded["decoded"]["/odom"], recorded["kept"]
    assert recorded["outcomes"] == ["done"] * STEPS and len(poses) == len(kept) > 50
    assert {p.frame_id for p in poses} == {"odom"}
    for pose, odom in zip(poses, kept):
        p, q = pose.pose.position, pose.pose.orientation
        assert (p.x, p.y, p.z, q.x, q.y) == (odom["x"], odom["y"], 0.0, 0.0, 0.0)
        assert math.remainder(yaw(q) - odom["yaw"], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    end = recorded["run"].sequencer.odometry.pose()  # the status's "odom" (controller.telemetry)
    assert (poses[-1].pose.position.x, poses[-1].pose.position.y) == (end["x"], end["y"])
    assert end["x"] > 0.15  # two flips carried it forward: the poses are not all the origin


def test_tf_puts_the_odom_frame_where_the_robot_started_and_the_belief_beside_the_truth(recorded):
    start, decoded = recorded["start"], recorded["decoded"]
    frames = [{t.child_frame_id: t for t in tf.transforms}["odom"] for tf in decoded["/tf"]]
    assert len(frames) == len(decoded["/odom"]) and {f.parent_frame_id for f in frames} == {"world"}
    first, last = frames[0], frames[-1]
    assert (last.translation, last.rotation) == (first.translation, first.rotation)  # fixed until a reset
    (x, y, _), (w, _, _, z) = start.origin
    assert math.dist((first.translation.x, first.translation.y), (x, y)) < 1e-3
    assert yaw(first.rotation) == pytest.approx(2 * math.atan2(z, w), abs=1e-3)
    believed = decoded["/odom"][-1].pose.position  # the odometry's pose, and the truth, both in the frame
    assert math.dist((believed.x, believed.y), start.position()) < 0.05


def test_rerun_has_the_odometry_as_series_and_as_a_pose_under_its_frame(recorded):
    entities, kept = recorded["entities"], recorded["kept"]
    xs = [row[0] for row in entities["/odom/x"]["rows"]["Scalars:scalars"]]
    assert xs == pytest.approx([o["x"] for o in kept])
    rows = entities["/odom/pose"]["rows"]
    translation = [row[0] for row in rows["Transform3D:translation"]]
    assert [c for t in translation for c in t[:2]] == pytest.approx([c for o in kept for c in (o["x"], o["y"])])
    assert len(entities["/odom"]["rows"]["Transform3D:translation"]) == len(kept)
