"""A 2-cycle walk recorded to MCAP and CSV, read back with the `mcap` reader: topics, schemas, counts,
time stamps and the values against the twin; the walk is the same as without the recorder."""

import csv
import io
import json
import math
import subprocess
import sys

import pytest
from mcap.reader import make_reader
from PIL import Image
from typer.testing import CliRunner

from flipwalker import experiments
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.gait import GAIT_DT
from flipwalker.gait.estimator import tilt
from flipwalker.recording import CAMERA_HZ, Recorder, Tap, open_recorder
from flipwalker.recording.channels import SCALARS
from flipwalker.recording.look import FRAMES
from flipwalker.recording.topics import JSON_TOPICS, SCENE_PERIOD_NS, TOPICS, TWIN_ONLY, WELL_KNOWN, rotate
from flipwalker.sim.visual import VISUAL_GROUP
from mcap_read import PER_TICK, read_mcap

CYCLES = 2
START_NS = 1_700_000_000_000_000_000


def walk(recorder=None):
    """Flip-walk CYCLES cycles like run_flip, keeping the Run so the test can see the twin at the end."""
    run = experiments.Run(MODEL_L, seed=0, recorder=recorder)
    outcomes = [run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) for _ in range(4 * CYCLES)]
    return run, outcomes


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rec")
    recorder = open_recorder(mcap=folder / "run.mcap", csv=folder / "run.csv", metadata={"model": "L"})
    recorder.start_ns = START_NS
    try:
        run, outcomes = walk(recorder)
    finally:
        recorder.close()
    summary, messages, decoded, metadata = read_mcap(folder / "run.mcap")
    with open(folder / "run.csv", newline="") as f:
        rows = list(csv.reader(f))
    return {"run": run, "outcomes": outcomes, "recorder": recorder, "summary": summary, "messages": messages,
            "decoded": decoded, "rows": rows, "metadata": metadata, "size": (folder / "run.mcap").stat().st_size}


def test_recording_does_not_change_the_walk(recorded):
    plain, outcomes = walk()
    run = recorded["run"]
    assert outcomes == recorded["outcomes"] == ["done"] * 4 * CYCLES
    assert run.twin.segment_pose("a") == plain.twin.segment_pose("a")  # bit for bit: no extra noise drawn
    assert run.twin.power.energy == plain.twin.power.energy


def test_every_topic_with_its_schema_and_one_message_per_tick(recorded):
    summary, messages, frames = recorded["summary"], recorded["messages"], recorded["recorder"].frames
    schemas = {c.topic: (summary.schemas[c.schema_id], c.message_encoding) for c in summary.channels.values()}
    assert sorted(schemas) == TOPICS
    for topic, name in WELL_KNOWN.items():
        schema, encoding = schemas[topic]
        assert (schema.name, schema.encoding, encoding) == ("foxglove." + name, "protobuf", "protobuf")
    for topic, spec in JSON_TOPICS.items():
        schema, encoding = schemas[topic]
        assert (schema.name, schema.encoding, encoding) == (spec["title"], "jsonschema", "json")
        assert json.loads(schema.data) == spec
    sim = recorded["run"].twin.now() - recorded["recorder"].started
    assert frames == round(sim / GAIT_DT)
    counts = {topic: len(messages[topic]) for topic in TOPICS}
    assert all(counts[topic] == frames for topic in PER_TICK), counts
    assert counts["/commands"] == 2 * 4 * CYCLES  # each step given, then its outcome
    assert counts["/camera/onboard"] == math.floor((sim - GAIT_DT) * CAMERA_HZ + 1e-6) + 1  # from the first tick
    shots = [m.log_time for _, m in messages["/camera/onboard"]]
    assert all(abs(b - a - 1e9 / CAMERA_HZ) <= 1 for a, b in zip(shots, shots[1:]))
    assert recorded["metadata"]["flipwalker"]["model"] == "L"
    from flipwalker.versions import versions
    assert recorded["metadata"]["versions"] == {k: str(v) for k, v in versions().items()}  # what it ran on


def test_time_stamps_rise_by_one_gait_tick_from_the_start(recorded):
    for topic in PER_TICK:
        times = [m.log_time for _, m in recorded["messages"][topic]]
        assert times[0] == START_NS + round(GAIT_DT * 1e9)
        steps = {b - a for a, b in zip(times, times[1:])}
        assert max(steps) - min(steps) <= 2 and abs(min(steps) - GAIT_DT * 1e9) <= 1, (topic, steps)
    scene = recorded["decoded"]["/scene"]
    stamps = [e.entities[0].timestamp.ToNanoseconds() for e in scene]
    assert stamps == [m.log_time for _, m in recorded["messages"]["/scene"]]
    assert stamps[0] == START_NS + round(GAIT_DT * 1e9) and len(stamps) == scenes(len(recorded["messages"]["/tf"]))
    assert {b - a for a, b in zip(stamps, stamps[1:])} <= set(range(SCENE_PERIOD_NS, SCENE_PERIOD_NS + 20_000_001))


def scenes(frames):
    """How many /scene messages `frames` gait ticks hold: the first tick's, then one a period."""
    return 1 + math.floor((frames - 1) * GAIT_DT * 1e9 / SCENE_PERIOD_NS + 1e-9)


def placed_shapes(scene, tf):
    """Every shape's centre in the world: its entity's frame carried to the world through /tf's transforms."""
    parent = {t.child_frame_id: t for t in tf.transforms}

    def to_world(frame, position):
        while frame != "world":
            t = parent[frame]
            offset = rotate((t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z), position)
            position = (t.translation.x + offset[0], t.translation.y + offset[1], t.translation.z + offset[2])
            frame = t.parent_frame_id
        return position

    return [to_world(e.frame_id, (p.pose.position.x, p.pose.position.y, p.pose.position.z))
            for e in scene.entities for p in (*e.cubes, *e.cylinders, *e.spheres)]


def test_the_last_messages_are_the_twin_at_the_end(recorded):
    twin, decoded = recorded["run"].twin, recorded["decoded"]
    last = {topic: json.loads(recorded["messages"][topic][-1][1].data) for topic in JSON_TOPICS}
    placed, frames = placed_shapes(decoded["/scene"][-1], decoded["/tf"][-1]), twin.model.geom_bodyid
    visual = [g for g in range(twin.model.ngeom) if twin.model.geom_group[g] == VISUAL_GROUP]
    riding = [g for g in visual if twin.model.body(frames[g]).name in FRAMES]  # not a wheel's: those spin
    assert len(placed) == len(visual) and len(riding) >= 30
    for g in riding:  # each shape, through /tf, where the twin has its geom (within a leg's creep in a tick)
        assert min(math.dist(p, twin.data.geom_xpos[g]) for p in placed) < 1e-4, twin.model.geom(g).name
    transforms = {(t.parent_frame_id, t.child_frame_id): t for t in decoded["/tf"][-1].transforms}
    assert set(transforms) == {("world", "a"), ("world", "b"), ("a", "a_legs"), ("b", "b_legs"), ("a", "onboard"),
                               ("world", "odom")}
    assert transforms["world", "b"].translation.x == pytest.approx(twin.segment_pose("b")[0][0], abs=1e-12)
    legs = transforms["a", "a_legs"]  # the servo axis sits on the segment's mid-plane, turned about y
    assert (legs.translation.y, legs.translation.z, legs.rotation.x, legs.rotation.z) == pytest.approx((0, 0, 0, 0),
                                                                                                      abs=1e-6)
    servo = twin.model.joint("a_servo")  # the poses are the step's kinematics, before it moved the joint on:
    creep = abs(float(twin.data.qvel[twin.model.jnt_dofadr[servo.id]])) * twin.model.opt.timestep  # a leg still
    assert 2 * math.atan2(-legs.rotation.y, legs.rotation.w) == pytest.approx(twin.true_leg_angle("a"),  # settling
                                                                              abs=1e-6 + creep)
    for topic, angle in (("/legs", twin.leg_angle), ("/legs/target", lambda s: float(twin.data.actuator("servo_" + s).ctrl[0]))):
        joints = {j.name: j.position for j in decoded[topic][-1].joints}
        assert joints == {"a": pytest.approx(angle("a"), abs=1e-12), "b": pytest.approx(angle("b"), abs=1e-12)}
    assert last["/gait"]["pose"] == "flat" and last["/gait"]["flips_ok"] == 4 * CYCLES
    assert last["/battery"]["voltage"] == twin.battery()[0] and last["/battery"]["power"] > 0
    assert last["/imu/a"]["acc"]["z"] == pytest.approx(9.81, abs=0.5)  # lying flat at rest, face up
    estimator = recorded["run"].sequencer.estimator  # the IMUs logged are the readings the gait got
    for s in "ab":
        acc, gyro = last["/imu/" + s]["acc"], last["/imu/" + s]["gyro"]
        assert (tilt((acc["x"], acc["y"], acc["z"])), gyro["y"]) == (estimator.pitch[s], estimator.rate[s])
    logs = [m.message for m in decoded["/commands"]]
    assert logs[:2] == ["#1 step direction=forward", "#1 step: done"] and logs[-1] == f"#{4 * CYCLES} step: done"
    jpeg = decoded["/camera/onboard"][-1]
    assert jpeg.format == "jpeg" and Image.open(io.BytesIO(jpeg.data)).size == (320, 240)


def test_every_images_frame_has_a_transform_the_optical_way(recorded):
    """Foxglove places an image by its frame_id's transform: the optical frame, looking along its +z (the
    segment's +x, forward), x right and y down, at the camera's mount in segment a."""
    decoded, model = recorded["decoded"], recorded["run"].twin.model
    children = {t.child_frame_id for tf in decoded["/tf"] for t in tf.transforms}
    assert {image.frame_id for image in decoded["/camera/onboard"]} <= children
    mount = next(t for t in decoded["/tf"][-1].transforms if t.child_frame_id == "onboard")
    q = (mount.rotation.w, mount.rotation.x, mount.rotation.y, mount.rotation.z)
    assert rotate(q, (0, 0, 1)) == pytest.approx((1, 0, 0), abs=1e-9)  # looks forward
    assert rotate(q, (0, 1, 0)) == pytest.approx((0, 0, -1), abs=1e-9)  # image down is the segment's down
    camera = model.camera("onboard").id
    assert (mount.translation.x, mount.translation.y, mount.translation.z) == pytest.approx(model.cam_pos[camera])


def test_csv_has_one_row_per_tick_with_the_same_numbers(recorded):
    header, *rows = recorded["rows"]
    assert header == [name for name, _ in SCALARS] and len(rows) == recorded["recorder"].frames
    col = {name: i for i, name in enumerate(header)}
    times = [float(r[col["time_s"]]) for r in rows]
    assert all(b > a for a, b in zip(times, times[1:]))
    twin, last = recorded["run"].twin, rows[-1]
    assert float(last[col["true_a_x_m"]]) == twin.segment_pose("a")[0][0]  # repr round-trips exactly
    assert float(last[col["leg_b_rad"]]) == twin.leg_angle("b")
    assert last[col["gait_flips_ok"]] == str(4 * CYCLES) and last[col["gait_pose"]] == "flat"
    assert sum(bool(r[col["events"]]) for r in rows) == 2 * 4 * CYCLES  # a step's start, and its outcome


def test_tap_keeps_what_the_body_took_and_nothing_it_refused():
    from flipwalker.sim import Twin

    twin = Twin()
    tap = Tap(twin)
    tap.set_leg("a", 0.5)
    with pytest.raises(ValueError):
        tap.set_leg("b", 9.0)
    with pytest.raises(ValueError):
        tap.set_wheels(2.0, 0.0)
    assert tap.targets == {"a": 0.5, "b": 0.0} and tap.duties == (0.0, 0.0)
    assert tap.imu("b") == tap.sensed["b"] and tap.sensed["a"] is None


def test_a_recorder_as_a_plain_frame_hook_logs_the_twin(tmp_path):
    recorder = Recorder([], camera_hz=0)
    frames = []
    experiments.run_drive(MODEL_L, distance=0.05, frame_hook=lambda twin: frames.append(recorder(twin)))
    assert len(frames) == recorder.frames > 2 and frames[-1].truth["poses"]["a"][0][0] > 0.05
    assert frames[-1].gait == {} and frames[-1].jpeg is None


def test_a_robots_recording_has_no_twin_topics(tmp_path):
    from flipwalker.gait.sequencer import Sequencer
    from flipwalker.sim import Twin

    recorder = open_recorder(mcap=tmp_path / "robot.mcap")
    body = recorder.tap(Twin())  # any Body: what the robot's drivers would be
    recorder.follow(Sequencer(body))
    recorder.note("Warning", "#1 drive: cancelled")
    for _ in range(3):
        frame = recorder(None)
    recorder.close()
    assert frame.truth is None and frame.jpeg is None and frame.gait["pose"] == "flat"
    with open(tmp_path / "robot.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert sorted(c.topic for c in summary.channels.values()) == sorted(set(TOPICS) - set(TWIN_ONLY))
    with pytest.raises(RuntimeError, match="tap"):
        Recorder([])(None)


runner = CliRunner()


def test_run_flat_writes_the_log_and_the_csv(tmp_path):
    log, table = tmp_path / "run.mcap", tmp_path / "run.csv"
    result = runner.invoke(app, ["run", "flat", "--mode", "drive", "--distance", "100", "--json", "--log", str(log),
                                 "--csv", str(table)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    with open(log, "rb") as f:
        summary = make_reader(f).get_summary()
    counts = summary.statistics.channel_message_counts
    frames = round(data["sim_seconds"] / GAIT_DT)
    topic = {c.topic: c.id for c in summary.channels.values()}
    assert counts[topic["/tf"]] == frames and counts[topic["/scene"]] == scenes(frames)
    assert counts[topic["/commands"]] >= 2
    assert len(table.read_text().splitlines()) == frames + 1


@pytest.mark.parametrize("args, message", [
    (["--log", "run.bag"], "must end in .mcap"),
    (["--csv", "run.txt"], "must end in .csv"),
    (["--log", "/no/such/folder/run.mcap"], "no folder"),
])
def test_bad_log_options_are_one_line(args, message):
    result = runner.invoke(app, ["run", "flat", *args])
    assert result.exit_code == 2 and message in result.output
    assert len(result.output.strip().splitlines()) == 1, result.output


WITHOUT_FOXGLOVE = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == 'foxglove':
            raise ImportError('No module named ' + repr(name), name=name)
sys.meta_path.insert(0, Block())
from flipwalker.cli import main
sys.argv = ['flipwalker', 'run', 'flat', '--log', sys.argv[1]]
main()
"""


def test_without_the_log_extra_the_option_says_what_to_install(tmp_path):
    done = subprocess.run([sys.executable, "-c", WITHOUT_FOXGLOVE, str(tmp_path / "run.mcap")], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and "flipwalker[log]" in done.stderr, done.stderr[-2000:]
    assert len(done.stderr.strip().splitlines()) == 1 and not (tmp_path / "run.mcap").exists()
