"""`serve --robot URL --log`: a robot's telemetry records become frames, and one it cannot read (a JSON
list, a field that is not a number) is skipped and counted, never the end of the recording."""

import copy

from flipwalker.recording import open_recorder
from flipwalker.recording.served import RobotLog, unreadable
from mcap_read import read_mcap

GOOD = {"uptime": 1.0, "mode": "idle", "config": {"pose": "flat"}, "legs": {"a": 0.0, "b": 10.0},
        "imu": {"a": {"acc": [0.0, 0.0, 9.81], "gyro": [0.0, 0.0, 0.0]}, "b": None},
        "wheels": {"left": 0.0, "right": 0.0}, "battery": {"v": 3.9, "i": 0.4, "p": 1.56}}


def _with(path, value):
    record = copy.deepcopy(GOOD)
    *outer, last = path
    place = record
    for key in outer:
        place = place[key]
    place[last] = value
    return record


BAD = [[1, 2, 3], "telemetry", None, _with(["legs", "a"], "x"), _with(["battery"], [3.9, 0.4]),
       _with(["imu", "a", "acc"], [0.0, 9.81]), _with(["uptime"], True), {"uptime": 2.0}]


def test_a_record_it_cannot_read_is_skipped_counted_and_noted_once(tmp_path):
    assert unreadable(GOOD) is None and all(unreadable(r) for r in BAD)
    recorder = open_recorder(mcap=tmp_path / "robot.mcap", camera_hz=0)
    log = RobotLog(recorder)
    for bad in BAD[:2]:  # before the first good one: no tap yet
        assert log.telemetry(bad) is None
    log.telemetry(GOOD)
    for bad in BAD[2:]:
        assert log.telemetry(bad) is None
    log.telemetry(_with(["uptime"], 1.5))
    recorder.close()
    assert log.skipped == len(BAD)
    summary, messages, _, _ = read_mcap(tmp_path / "robot.mcap")
    assert summary is not None and len(messages["/legs"]) == 2  # both good records, the file whole
    notes = [m for _, m in messages["/commands"]]
    assert len(notes) == 1 and b"telemetry record skipped" in notes[0].data
