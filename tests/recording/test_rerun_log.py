"""A 1-cycle walk recorded to a Rerun .rrd and an MCAP file at once, the .rrd read back with rerun-sdk's own
reader (rerun.chunk.RrdReader): every topic as its entity path, a row per tick, rising times, the same IMU
and leg values as the MCAP file, the camera at 5 Hz, the scene against the twin; `--log X.rrd`'s bad paths."""

import io
import json
import math
import subprocess
import sys

import pytest
from PIL import Image
from rerun.chunk import RrdReader
from typer.testing import CliRunner

from flipwalker import experiments
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.gait import GAIT_DT
from flipwalker.recording import CAMERA_HZ, CAMERA_SIZE, Recorder, open_recorder
from flipwalker.recording.look import shapes
from flipwalker.recording.rerun_log import RerunLog
from flipwalker.recording.topics import TOPICS, TWIN_ONLY
from mcap_read import read_mcap

CYCLES = 1
START_NS = 1_700_000_000_000_000_000
PER_TICK = ("/imu/a/acc", "/imu/b/gyro", "/wheels/duty", "/battery/voltage", "/gait/progress", "/legs",
            "/legs/target", "/tf/a", "/tf/a/a_legs", "/tf/a/onboard", "/tf/b/b_legs")


def read_rrd(path):
    """{entity: {"static": {column: its instances}, "rows": {column: [a row's instances, in time order]}}},
    and the file's recording ids."""
    reader = RrdReader(path)
    out = {}
    for chunk in reader.stream():
        entity = out.setdefault(chunk.entity_path, {"static": {}, "rows": {}})
        batch = chunk.to_record_batch().to_pydict()
        if chunk.is_static:
            entity["static"].update({k: v[-1] for k, v in batch.items()})
            continue
        for column, values in batch.items():
            entity["rows"].setdefault(column, []).extend(values)
    for entity in out.values():
        rows = entity["rows"]
        if rows:
            order = sorted(range(len(rows["time"])), key=lambda i: (rows["time"][i], rows["rerun.controls.RowId"][i]))
            entity["rows"] = {k: [v[i] for i in order] for k, v in rows.items()}
    return out, [r.recording_id for r in reader.recordings()]


def one(rows):
    """Each row's single instance (a row holds a list of them)."""
    assert all(len(row) == 1 for row in rows)
    return [row[0] for row in rows]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rrd")
    recorder = open_recorder(mcap=folder / "run.mcap", rrd=folder / "run.rrd", metadata={"model": "L"})
    recorder.start_ns = START_NS
    run = experiments.Run(MODEL_L, seed=0, recorder=recorder)
    try:
        outcomes = [run.command({"cmd": "step", "direction": "forward"}, timeout=20.0) for _ in range(4 * CYCLES)]
    finally:
        recorder.close()
    entities, ids = read_rrd(folder / "run.rrd")
    _, messages, decoded, _ = read_mcap(folder / "run.mcap")
    return {"run": run, "outcomes": outcomes, "frames": recorder.frames, "entities": entities, "ids": ids,
            "messages": messages, "decoded": decoded, "sim": run.twin.now() - recorder.started}


def test_every_topic_is_an_entity_path_with_a_row_per_tick(recorded):
    entities, frames = recorded["entities"], recorded["frames"]
    assert recorded["outcomes"] == ["done"] * 4 * CYCLES and len(recorded["ids"]) == 1
    assert frames == round(recorded["sim"] / GAIT_DT)
    missing = [t for t in TOPICS if not any(e == t or e.startswith(t + "/") for e in entities)]
    assert not missing, sorted(entities)
    counts = {e: len(entities[e]["rows"].get("time", ())) for e in PER_TICK}
    assert all(n == frames for n in counts.values()), (frames, counts)
    assert len(entities["/commands"]["rows"]["time"]) == len(recorded["messages"]["/commands"]) == 2 * 4 * CYCLES
    assert entities["/imu/a/acc"]["static"]["SeriesLines:names"] == ["x", "y", "z"]


def test_times_rise_by_one_gait_tick_on_both_timelines(recorded):
    rows = recorded["entities"]["/imu/a/acc"]["rows"]
    stamps = [t.value for t in rows["time"]]  # ns since the Unix epoch
    body = [d.value for d in rows["body_time"]]  # ns of the body's clock
    assert stamps[0] == START_NS + round(GAIT_DT * 1e9)
    steps = {b - a for a, b in zip(stamps, stamps[1:])}
    assert max(steps) - min(steps) <= 2 and abs(min(steps) - GAIT_DT * 1e9) <= 1, steps
    assert all(b > a for a, b in zip(body, body[1:]))
    offsets = {s - b for s, b in zip(stamps, body)}
    assert max(offsets) - min(offsets) <= 2  # one clock: the stamp is the start plus the body time


def test_the_values_are_the_mcap_files(recorded):
    entities, messages, decoded = recorded["entities"], recorded["messages"], recorded["decoded"]
    for s in "ab":
        imu = [json.loads(m.data) for _, m in messages["/imu/" + s]]
        for field in ("acc", "gyro"):
            rows = entities[f"/imu/{s}/{field}"]["rows"]
            assert [t.value for t in rows["time"]] == [m.log_time for _, m in messages["/imu/" + s]]
            assert rows["Scalars:scalars"] == [[v[field][k] for k in "xyz"] for v in imu]
    assert entities["/legs"]["rows"]["Scalars:scalars"] == [[j.position for j in m.joints] for m in decoded["/legs"]]
    battery = [json.loads(m.data)["power"] for _, m in messages["/battery"]]
    assert one(entities["/battery/power"]["rows"]["Scalars:scalars"]) == battery
    phases = one(entities["/gait/phase"]["rows"]["TextLog:text"])
    seen = [json.loads(m.data)["phase"] for _, m in messages["/gait"]]
    assert phases == [p for i, p in enumerate(seen) if i == 0 or p != seen[i - 1]]  # each change, once
    commands = entities["/commands"]["rows"]
    assert one(commands["TextLog:text"]) == [m.message for m in decoded["/commands"]]
    assert one(commands["TextLog:text"])[:2] == ["#1 step direction=forward", "#1 step: done"]
    assert set(one(commands["TextLog:level"])) == {"INFO"}


def test_the_camera_at_5_hz_under_a_pinhole(recorded):
    entity = recorded["entities"]["/camera/onboard"]
    stamps = [t.value for t in entity["rows"]["time"]]
    assert stamps == [m.log_time for _, m in recorded["messages"]["/camera/onboard"]] and len(stamps) > 5
    assert all(abs(b - a - 1e9 / CAMERA_HZ) <= 1 for a, b in zip(stamps, stamps[1:]))
    jpeg = bytes(one(entity["rows"]["EncodedImage:blob"])[-1])
    assert Image.open(io.BytesIO(jpeg)).size == CAMERA_SIZE
    assert set(one(entity["rows"]["EncodedImage:media_type"])) == {"image/jpeg"}
    pinhole = entity["static"]
    assert pinhole["Pinhole:resolution"] == [list(CAMERA_SIZE)]
    assert pinhole["Pinhole:parent_frame"] == ["tf#/tf/a/onboard"]  # /tf's onboard frame
    fy = pinhole["Pinhole:image_from_camera"][0][4]  # a 3x3, column-major: [1][1] either way
    assert 2 * math.degrees(math.atan(CAMERA_SIZE[1] / 2 / fy)) == pytest.approx(70.0, abs=1e-3)  # the model's fovy


def test_the_scene_is_the_twin_at_the_end(recorded):
    entities, twin = recorded["entities"], recorded["run"].twin
    look = shapes(twin.model)
    for frame, kind, archetype, field, entity in (("a", "box", "Boxes3D", "half_sizes", "/tf/a"),
                                                  ("b_legs", "sphere", "Ellipsoids3D", "half_sizes", "/tf/b/b_legs"),
                                                  ("a_legs", "cylinder", "Cylinders3D", "lengths", "/tf/a/a_legs")):
        static = entities[f"/scene/{frame}/{kind}"]["static"]
        assert static["CoordinateFrame:frame"] == ["tf#" + entity]
        ours = [size for f, k, size, *_ in look if (f, k) == (frame, kind)]
        assert len(static[f"{archetype}:{field}"]) == len(ours) > 0
    box = [size for f, k, size, *_ in look if (f, k) == ("a", "box")][0]
    assert entities["/scene/a/box"]["static"]["Boxes3D:half_sizes"][0] == pytest.approx([v / 2 for v in box])
    for s in "ab":
        position, (w, x, y, z) = twin.segment_pose(s)
        last = entities[f"/tf/{s}"]["rows"]
        assert one(last["Transform3D:translation"])[-1] == pytest.approx(position, abs=1e-6)  # float32 in Rerun
        assert one(last["Transform3D:quaternion"])[-1] == pytest.approx([x, y, z, w], abs=1e-6)
    mount = one(entities["/tf/a/onboard"]["rows"]["Transform3D:translation"])[-1]
    assert mount == pytest.approx(twin.model.cam_pos[twin.model.camera("onboard").id], abs=1e-6)


def _robot_recorder(path):
    """A Recorder into `path` that logs with no twin, the robot's way."""
    from flipwalker.gait.sequencer import Sequencer
    from flipwalker.sim import Twin

    recorder = Recorder([RerunLog(path)], camera_hz=0)
    recorder.follow(Sequencer(recorder.tap(Twin())))
    return recorder


def test_two_recordings_in_one_process_do_not_mix_and_a_robots_has_no_twin_topics(tmp_path):
    import rerun as rr

    runs = [(_robot_recorder(tmp_path / "one.rrd"), 3), (_robot_recorder(tmp_path / "two.rrd"), 5)]
    for tick in range(5):  # interleaved, as two runs in one process would
        for recorder, frames in runs:
            if tick < frames:
                recorder(None)
    for recorder, _ in runs:
        recorder.close()
    (one, ids_one), (two, ids_two) = read_rrd(tmp_path / "one.rrd"), read_rrd(tmp_path / "two.rrd")
    assert len(one["/legs"]["rows"]["time"]) == 3 and len(two["/legs"]["rows"]["time"]) == 5
    assert ids_one != ids_two and rr.get_global_data_recording() is None
    assert not [e for e in one if any(e == t or e.startswith(t + "/") for t in TWIN_ONLY)], sorted(one)


runner = CliRunner()


@pytest.mark.parametrize("make, args, message", [
    (None, ["--log", "/no/such/folder/run.rrd"], "no folder"),
    ("dir", ["--log", "{tmp}/run.rrd"], "cannot open"),  # a folder by that name: not a file it can write
    (None, ["--log", "{tmp}/a.rrd", "--log", "{tmp}/b.rrd"], "one .mcap and one .rrd at most"),
    (None, ["--log", "{tmp}/run.bag"], "must end in .mcap (Foxglove) or .rrd (Rerun)"),
])
def test_bad_rrd_paths_are_one_line(tmp_path, make, args, message):
    if make == "dir":
        (tmp_path / "run.rrd").mkdir()
    result = runner.invoke(app, ["run", "flat", *[a.format(tmp=tmp_path) for a in args]])
    assert result.exit_code == 2 and message in result.output, result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output


WITHOUT_RERUN = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == 'rerun':
            raise ImportError('No module named ' + repr(name), name=name)
sys.meta_path.insert(0, Block())
from flipwalker.cli import main
sys.argv = ['flipwalker', 'run', 'flat', '--log', sys.argv[1]]
main()
"""

NOT_IMPORTED = """
import atexit, sys
atexit.register(lambda: print('rerun imported' if 'rerun' in sys.modules else 'rerun not imported'))
from flipwalker.cli import main
sys.argv = ['flipwalker', 'run', 'flat', '--cycles', '1', '--json', '--log', sys.argv[1]]
main()
"""


def test_without_the_rerun_extra_the_option_says_what_to_install(tmp_path):
    done = subprocess.run([sys.executable, "-c", WITHOUT_RERUN, str(tmp_path / "run.rrd")], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and "flipwalker[rerun]" in done.stderr, done.stderr[-2000:]
    assert len(done.stderr.strip().splitlines()) == 1 and not (tmp_path / "run.rrd").exists()


def test_a_run_without_an_rrd_never_imports_rerun(tmp_path):
    done = subprocess.run([sys.executable, "-c", NOT_IMPORTED, str(tmp_path / "run.mcap")], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().splitlines()[-1] == "rerun not imported" and (tmp_path / "run.mcap").exists()
