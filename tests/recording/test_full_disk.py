"""A recording on a disk that fills up: the file ends cleanly where the disk stopped and reads back with every
frame up to there (the `mcap` reader, tests/mcap_read.py), one line says what it holds and why, the run (or
the served twin) goes on, and /api/twin says the recording stopped.

Two kinds of full disk. A real one where this machine lets a test have it without privileges: /dev/full (every
write: ENOSPC) and a small tmpfs mounted in a user namespace (`unshare -rm`; skipped where there is none),
and a file size limit (RLIMIT_FSIZE: EFBIG). Otherwise `Disk`, a model of a disk of N bytes put under
recording.output (its write, fallocate and ftruncate calls): a write past the room left writes what fits, then
raises OSError(ENOSPC); the bytes still go to the real files in tmp_path.
"""

import errno
import json
import os
import shutil
import signal
import subprocess
import sys

import httpx
import pytest
from typer.testing import CliRunner

from flipwalker import experiments
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.recording import open_recorder, output
from flipwalker.recording.csv_log import CsvLog
from flipwalker.recording.mcap_log import MAGIC, SPARE, McapLog
from flipwalker.recording.output import RecordingStopped
from mcap_read import PER_TICK, read_mcap
from polling import wait_for

START_NS = 1_700_000_000_000_000_000
ENOSPC = "[Errno %d] %s" % (errno.ENOSPC, os.strerror(errno.ENOSPC))
STEP = output.SPARE_STEP  # the spare's top-up step
cli = CliRunner()


class Disk:
    """A disk of `capacity` bytes under recording.output; see the module docstring."""

    def __init__(self, capacity):
        self.capacity = capacity
        self.files = {}  # inode -> [size, allocated]

    def _file(self, fd):
        stat = os.fstat(fd)
        file = self.files.setdefault(stat.st_ino, [0, 0])
        file[0] = stat.st_size
        return file

    def free(self):
        return self.capacity - sum(max(file) for file in self.files.values())

    def write(self, fd, data):
        file = self._file(fd)
        room = self.free() + max(file) - file[0]  # its own spare past its end, and the disk's free bytes
        if room <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return os.write(fd, data[:room])

    def allocate(self, fd, offset, length):
        file = self._file(fd)
        if offset + length - max(file) > self.free():
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        file[1] = max(file[1], offset + length)

    def truncate(self, fd, size):
        os.ftruncate(fd, size)
        self._file(fd)[1] = min(self._file(fd)[1], size)  # the blocks past the end go back


class HalfTheTopUp(Disk):
    """A Disk as small as a recording's own bytes make it: its size is set at the MCAP's first top-up of its
    spare (the allocation after the one at open) to the bytes in use then plus half what the top-up asks for.
    Nothing before needed more, so it is a disk of that size from the start; that top-up fails, and the MCAP
    ends in its spare, while the CSV beside it (its header so far) has room."""

    def __init__(self):
        super().__init__(1 << 40)
        self.allocations = 0

    def allocate(self, fd, offset, length):
        self.allocations += 1
        if self.allocations == 2:
            more = offset + length - max(self._file(fd))
            self.capacity = self.capacity - self.free() + more // 2
        super().allocate(fd, offset, length)


@pytest.fixture
def disk(monkeypatch):
    """disk(capacity, fallocate=True): a Disk of `capacity` bytes (or the Disk given) under recording.output
    from now on (fallocate=False: a file system without fallocate, so no spare)."""
    def make(capacity, fallocate=True):
        model = capacity if isinstance(capacity, Disk) else Disk(capacity)
        monkeypatch.setattr(output, "_write", model.write)
        monkeypatch.setattr(output, "_allocate", model.allocate if fallocate else None)
        monkeypatch.setattr(output, "_truncate", model.truncate)
        return model
    return make


class Frames:
    """A sink that keeps every Frame, to replay a walk into a sink on a full disk without walking again."""

    camera = True

    def __init__(self):
        self.frames = []

    def publish(self, frame):
        self.frames.append(frame)

    def close(self):
        pass


@pytest.fixture(scope="module")
def walked(tmp_path_factory):
    """The frames of a 4-cycle walk (eight MCAP chunks), and its MCAP and CSV on a disk with room."""
    folder = tmp_path_factory.mktemp("walked")
    recorder = open_recorder(mcap=folder / "run.mcap", csv=folder / "run.csv")
    kept = Frames()
    recorder.sinks.append(kept)
    recorder.start_ns = START_NS
    try:
        experiments.run_flip(MODEL_L, cycles=4, recorder=recorder)
    finally:
        recorder.close()
    _, messages, _, _ = read_mcap(folder / "run.mcap")
    return {"frames": kept.frames, "path": folder / "run.mcap", "messages": messages,
            "rows": (folder / "run.csv").read_text().splitlines()}


def replay(sink, frames):
    """Publish the frames into `sink`, then close it: the RecordingStopped line, if it stopped, else None."""
    try:
        for frame in frames:
            sink.publish(frame)
        sink.close()
    except RecordingStopped as stop:
        assert sink.stopped == str(stop)
        sink.publish(frames[-1])  # a stopped sink takes no more, and says nothing more
        sink.close()
        return str(stop)
    return None


def held(line):
    """The frames a stop line says its file holds."""
    return 0 if " holds no frames " in line else int(line.split(" holds its first ")[1].split()[0])


def assert_prefix(path, walked, frames):
    """The file reads back with the walk's first `frames` frames whole, message for message, and nothing the
    walk did not have; the count of each per-tick topic, and the summary (None: none)."""
    summary, messages, _, metadata = read_mcap(path)
    assert "versions" in metadata
    last = walked["frames"][frames - 1].stamp_ns
    for topic, full in walked["messages"].items():
        got = [(m.log_time, m.data) for _, m in messages.get(topic, [])]
        assert got == [(m.log_time, m.data) for _, m in full[:len(got)]], topic  # the walk's, in order
        assert len(got) >= sum(m.log_time <= last for _, m in full), topic  # every one up to the last frame
    return {topic: len(messages.get(topic, ())) for topic in PER_TICK}, summary


def test_a_full_disk_ends_the_mcap_with_its_summary_and_every_frame_up_to_it(tmp_path, walked, disk):
    model = disk(SPARE + STEP + 300_000)  # room for 300 kB of the walk's 730 beside the spare
    path = tmp_path / "run.mcap"
    line = replay(McapLog(path), walked["frames"])
    assert line is not None and line.startswith("recording stopped: %s holds its first " % path), line
    assert line.endswith("and reads back whole; writing more failed: " + ENOSPC), line
    frames = held(line)
    assert 0 < frames < len(walked["frames"])
    counts, summary = assert_prefix(path, walked, frames)
    assert set(counts.values()) == {frames}  # whole frames, no part of the next
    assert summary is not None and summary.chunk_indexes  # indexed: Foxglove seeks in it
    assert model.free() >= 0 and max(model.files[os.stat(path).st_ino]) == path.stat().st_size  # spare given back
    assert "%d frames (%.2f s)" % (frames, (frames - 1) * 0.02) in line


def test_without_a_spare_the_mcap_ends_after_its_last_whole_chunk(tmp_path, walked, disk):
    offset, chunks = len(MAGIC), []  # where the walk's own file has each chunk
    data = walked["path"].read_bytes()
    while offset < len(data) - len(MAGIC):
        opcode, length = data[offset], int.from_bytes(data[offset + 1:offset + 9], "little")
        chunks += [offset] if opcode == 0x06 else []
        offset += 9 + length
    assert len(chunks) > 2
    cut = chunks[len(chunks) // 2] + 1000
    disk(cut, fallocate=False)  # the middle chunk does not fit, nor does a spare
    path = tmp_path / "run.mcap"
    line = replay(McapLog(path), walked["frames"])
    assert line.endswith("and reads back front to back (its last chunk and summary did not fit); writing more "
                         "failed: " + ENOSPC), line
    frames = held(line)
    counts, summary = assert_prefix(path, walked, frames)
    assert summary is None and path.stat().st_size <= cut
    assert frames <= min(counts.values()) <= frames + 1 and max(counts.values()) < len(walked["frames"])


def test_a_disk_that_fills_with_the_summary_leaves_every_frame(tmp_path, walked, disk):
    disk(walked["path"].stat().st_size - 100, fallocate=False)  # the last write, the summary's end, fails
    path = tmp_path / "run.mcap"
    line = replay(McapLog(path), walked["frames"])
    assert line is not None and held(line) == len(walked["frames"]), line
    counts, summary = assert_prefix(path, walked, len(walked["frames"]))
    assert set(counts.values()) == {len(walked["frames"])} and summary is None


def test_a_file_size_limit_ends_the_mcap_too(tmp_path, walked):
    """RLIMIT_FSIZE, a real limit (Python ignores SIGXFSZ, so the write fails with EFBIG), in a child."""
    limit = 500_000
    code = ("import pickle, resource, sys; sys.path[:0] = %r\n"
            "from test_full_disk import McapLog, replay\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (%d, resource.RLIM_INFINITY))\n"
            "print(replay(McapLog(sys.argv[1]), pickle.load(sys.stdin.buffer)))" % (sys.path, limit))
    import pickle

    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "run.mcap")], capture_output=True,
                          input=pickle.dumps(walked["frames"]), timeout=120, cwd=os.path.dirname(__file__))
    line = done.stdout.decode().strip()
    assert done.returncode == 0 and line.endswith(os.strerror(errno.EFBIG)), (line, done.stderr[-2000:])
    counts, summary = assert_prefix(tmp_path / "run.mcap", walked, held(line))
    assert held(line) > 0 and summary is None and (tmp_path / "run.mcap").stat().st_size <= limit


def test_a_csv_on_a_full_disk_keeps_its_whole_rows(tmp_path, walked, disk):
    disk(100_000, fallocate=False)
    path = tmp_path / "run.csv"
    line = replay(CsvLog(path), walked["frames"])
    assert line is not None and line.endswith("and reads back whole; writing more failed: " + ENOSPC), line
    rows = path.read_text().splitlines()
    assert 0 < held(line) == len(rows) - 1 < len(walked["frames"]) and rows == walked["rows"][:len(rows)]


def test_run_flat_on_a_full_disk_prints_its_results_and_one_line_and_the_csv_goes_on(tmp_path, disk):
    model = disk(HalfTheTopUp())  # sized by the run's own first chunk: the MCAP stops there, the CSV goes on
    log, table = tmp_path / "run.mcap", tmp_path / "run.csv"
    result = cli.invoke(app, ["run", "--calibration", "datasheet", "flat", "--json", "--log", str(log), "--csv",
                              str(table)])  # the datasheet twin: its run, the shortest, sized the disk
    assert result.exit_code == 0, result.output
    assert model.allocations >= 2, "the MCAP never topped its spare up: the disk was never sized"
    data = json.loads(result.stdout)  # the results, whole
    assert data["outcome"] == "done"
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    line = lines[0]
    assert line.startswith("warning: recording stopped: %s holds its first " % log), line
    assert line.endswith("and reads back whole; writing more failed: " + ENOSPC), line
    frames, ticks = held(line), round(data["sim_seconds"] / 0.02)
    summary, messages, _, _ = read_mcap(log)
    assert 0 < frames < ticks and summary is not None
    assert {len(messages[topic]) for topic in PER_TICK} == {frames}
    assert len(table.read_text().splitlines()) == ticks + 1  # the other sink went on to the end


def test_a_full_disk_at_open_is_one_line(tmp_path, disk):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    for option, name in (("--log", "full.mcap"), ("--csv", "full.csv")):
        link = tmp_path / name
        link.symlink_to("/dev/full")  # a real device whose every write fails with ENOSPC
        result = cli.invoke(app, ["run", "flat", option, str(link)])
        assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1, result.output
        assert "cannot open %s: No space left on device" % link in result.output
        assert link.is_symlink()  # the user's link stays
    disk(SPARE)  # some room, but not for the spare an MCAP file starts with
    result = cli.invoke(app, ["run", "flat", "--log", str(tmp_path / "run.mcap")])
    assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1, result.output
    assert "No space left on device (a recording starts with 640 KiB free" in result.output
    assert not (tmp_path / "run.mcap").exists()


def test_the_served_twin_says_its_recording_stopped_and_why(tmp_path, disk):
    from flipwalker.server.app import create_app
    from flipwalker.server.backends import TwinBackend
    from flipwalker.server.runner import TwinRunner
    from live_server import AUTH, TOKEN, LiveServer

    disk(SPARE + STEP + 60_000)
    path = tmp_path / "serve.mcap"
    runner = TwinRunner.build(MODEL_L, recorder=open_recorder(mcap=path), speed=2.0).start()
    try:
        with LiveServer(create_app(TwinBackend(runner), TOKEN)) as server, \
                httpx.Client(base_url=server.url, headers=AUTH, timeout=10) as client:
            assert client.get("/api/twin").json()["recording"] is True
            state = wait_for(lambda: _stopped(client), 60, 0.1) or client.get("/api/twin").json()
            assert state["recording"] is False and state["trouble"] is None, state
            line = state["recording_error"]
            assert line.startswith("recording stopped: %s holds its first " % path), state
            assert line.endswith("reads back whole; writing more failed: " + ENOSPC), line
            sim = state["sim_time"]
            assert wait_for(lambda: client.get("/api/twin").json()["sim_time"] > sim, 5)  # the twin runs on
    finally:
        runner.close()
    summary, messages, _, _ = read_mcap(path)
    assert summary is not None and {len(messages[topic]) for topic in PER_TICK} == {held(line)}


def _stopped(client):
    """/api/twin's state once it says the recording stopped, else None."""
    state = client.get("/api/twin").json()
    return None if state["recording"] else state


def _end_session(process):
    """Stop `process` and everything it started, whatever the test left them doing: it was started in a
    session of its own, so the `flipwalker serve` its shell runs in the background (which a kill of the shell
    alone would leave running, holding its port and its tmpfs) goes with one SIGKILL to the group."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:  # the shell and serve have both exited already
        pass
    process.wait(timeout=30)
    for pipe in (process.stdout, process.stderr):
        pipe.close()


def _namespace_tmpfs():
    """Whether `unshare -rm` can mount a tmpfs here (a user namespace: no privileges needed)."""
    if not shutil.which("unshare"):
        return False
    probe = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt 2>/dev/null || "
                            "mount -t tmpfs -o size=64k tmpfs /tmp"], capture_output=True, timeout=30)
    return probe.returncode == 0


@pytest.mark.skipif(not sys.platform.startswith("linux") or not _namespace_tmpfs(),
                    reason="no user namespace to mount a small tmpfs in")
def test_run_flat_on_a_real_full_file_system(tmp_path):
    """A 680 KiB tmpfs: the MCAP's spare (640 KiB at the start) and its first chunks fill it (the whole file
    would be 750 kB, which it could not hold without a spare either); the run goes on."""
    disk_dir, out = tmp_path / "disk", tmp_path / "out"
    disk_dir.mkdir()
    out.mkdir()
    script = ('mount -t tmpfs -o size=680k tmpfs "$1" || exit 99; "$3" -m flipwalker run flat --json --log '
              '"$1/run.mcap"; code=$?; cp "$1/run.mcap" "$2/"; exit $code')
    done = subprocess.run(["unshare", "-rm", "sh", "-c", script, "sh", str(disk_dir), str(out), sys.executable],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    data = json.loads(done.stdout)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: recording stopped: %s/run.mcap holds its first "
                                                   % disk_dir), lines
    assert lines[0].endswith("reads back whole; writing more failed: " + ENOSPC), lines
    frames = held(lines[0])
    summary, messages, _, _ = read_mcap(out / "run.mcap")
    assert 0 < frames < round(data["sim_seconds"] / 0.02) and summary is not None
    assert {len(messages[topic]) for topic in PER_TICK} == {frames}
    assert data["outcome"] == "done"


@pytest.mark.skipif(not sys.platform.startswith("linux") or not _namespace_tmpfs(),
                    reason="no user namespace to mount a small tmpfs in")
def test_serve_log_on_a_real_full_file_system_says_so_in_api_twin(tmp_path):
    """`serve --log DIR` with DIR a 680 KiB tmpfs: /api/twin says the recording stopped, and why, while the
    twin runs on; the file it leaves reads back whole."""
    disk_dir, out = tmp_path / "disk", tmp_path / "out"
    disk_dir.mkdir()
    out.mkdir()
    script = ('mount -t tmpfs -o size=680k tmpfs "$1" || exit 99; trap \'kill -INT $pid\' INT; "$3" -m flipwalker '
              'serve --port 0 --token full-disk-token --speed 4 --state "$2/state.json" --log "$1" & pid=$!; '
              'wait $pid; wait $pid; code=$?; cp "$1"/*.mcap "$2/"; exit $code')
    process = subprocess.Popen(["unshare", "-rm", "sh", "-c", script, "sh", str(disk_dir), str(out),
                                sys.executable], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1"}, start_new_session=True)
    try:
        url = process.stdout.readline().split()[-1].split("#")[0]
        with httpx.Client(base_url=url, headers={"Authorization": "Bearer full-disk-token"}, timeout=10) as client:
            state = wait_for(lambda: _stopped(client), 60, 0.2) or client.get("/api/twin").json()
            sim = state["sim_time"]
            assert wait_for(lambda: client.get("/api/twin").json()["sim_time"] > sim, 5)  # the twin runs on
        process.send_signal(signal.SIGINT)
        _, errors = process.communicate(timeout=30)
    finally:
        _end_session(process)
    line = state["recording_error"] or ""
    assert state["recording"] is False and line.startswith("recording stopped: %s/serve-" % disk_dir), state
    assert line.endswith("reads back whole; writing more failed: " + ENOSPC), line
    assert errors.count("warning: recording stopped: ") == 1, errors[-3000:]  # and once on the console
    (path,) = out.glob("*.mcap")
    summary, messages, _, _ = read_mcap(path)
    assert summary is not None and {len(messages[topic]) for topic in PER_TICK} == {held(line)}


def test_a_recording_gives_back_its_spare(tmp_path):
    """On the real file system: once closed, the file's blocks are its bytes, not its bytes and the spare."""
    path = tmp_path / "run.mcap"
    recorder = open_recorder(mcap=path)
    recorder.close()
    stat = path.stat()
    assert stat.st_blocks * 512 < stat.st_size + output.SPARE_STEP, (stat.st_blocks, stat.st_size)
