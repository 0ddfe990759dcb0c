"""Floor 4: logging a run, to an MCAP file (Foxglove), a CSV file, or live to Foxglove over a WebSocket.

One `Recorder` per run, given its sinks (`McapLog`, `CsvLog`, `RerunLog`, `LiveServer`: each takes a Frame with
`publish` and ends with `close`). The gait talks to its body through the recorder's `tap`, the recorder
`follow`s the sequencer, hears of each `command` and `outcome`, and is called once per gait tick with the
twin (or None on the real robot), after the physics stepped: a frame hook. `experiments.Run(recorder=...)`
does all of that; `open_recorder` builds one from file names.

    recorder = open_recorder(mcap="run.mcap", csv="run.csv")
    try:
        experiments.run_flip(MODEL_L, cycles=2, recorder=recorder)
    finally:
        recorder.close()

A sink whose file cannot take more (a full disk) ends it cleanly where the disk stopped and raises
RecordingStopped with one line saying what the file holds and why; the recorder drops that sink, keeps the
line in `stopped`, hands it to `on_stop`, and goes on with the others: the run is not stopped by it.

Topics and schemas: recording.topics; the scalar columns: recording.channels.SCALARS.
"""

from __future__ import annotations

import time

from flipwalker import protocol
from flipwalker.recording.channels import Frame, Tap, Truth, sample
from flipwalker.recording.output import RecordingStopped

CAMERA_HZ = 5.0  # onboard camera frames per second of body time in a recording
CAMERA_SIZE = (320, 240)  # the onboard camera's width and height, px (as the served twin streams it)


class RecordingError(RuntimeError):
    """A recording cannot be opened (a package missing, a file that cannot be written): one sentence."""


class Recorder:
    """Turns each gait tick into a Frame and hands it to every sink; see the module docstring."""

    def __init__(self, sinks, camera_hz: float = CAMERA_HZ, start_ns: int | None = None):
        if not camera_hz >= 0.0:
            raise ValueError(f"camera_hz {camera_hz!r}: allowed >= 0 (0: no camera)")
        self.sinks = list(sinks)
        self.start_ns = time.time_ns() if start_ns is None else int(start_ns)  # the run's start, Unix ns
        self.frames = 0
        self.stopped = []  # a line for each sink that ended early (RecordingStopped): what it holds and why
        self.on_stop = None  # called with each such line as it comes (the CLI prints it, the server shows it)
        self._period = 1.0 / camera_hz if camera_hz > 0 and any(getattr(s, "camera", False) for s in self.sinks) \
            else None
        self._next_camera = None  # body time of the next camera frame
        self._tap = self._sequencer = self._truth = self._pending = self._rendered = None
        self._events, self._ids = [], 0
        self.started = None  # the body clock, s, when the run began (it need not start at 0: a Twin's runs on)

    # -- what the run tells it ----------------------------------------------------------------------

    def tap(self, body) -> Tap:
        """The body the gait should talk to: `body`, with what passes kept for the log."""
        self._tap = Tap(body)
        self.started = body.now()
        return self._tap

    def follow(self, sequencer) -> None:
        """Log this sequencer's phase, configuration estimate and flip counts each tick."""
        self._sequencer = sequencer

    def command(self, command: dict) -> None:
        """A validated protocol command was given (a drive given while one runs supersedes it)."""
        self._ids += 1
        if self._pending is not None:
            self.note("Info", "#%d %s: superseded by #%d" % (*self._pending, self._ids))
        args = " ".join("%s=%s" % (k, v) for k, v in command.items() if k != "cmd" and v is not None)
        self._pending = (self._ids, command["cmd"])
        self.note("Info", ("#%d %s %s" % (self._ids, command["cmd"], args)).rstrip())

    def outcome(self, outcome) -> None:
        """The running command's outcome (protocol.DONE or 'failed: ...'); None: still running."""
        if outcome is None or self._pending is None:
            return
        level = "Info" if outcome == protocol.DONE else "Error"
        self.note(level, "#%d %s: %s" % (*self._pending, outcome))
        self._pending = None

    def note(self, level: str, text: str) -> None:
        """Log one line on /commands with the next frame: level "Info", "Warning" or "Error" (the server can
        log its controller's records here: "#12 drive: done")."""
        self._events.append((level, text))

    # -- the frame hook ----------------------------------------------------------------------------

    def __call__(self, twin=None) -> Frame:
        """Log this tick. With a twin: its ground truth, and the onboard camera at camera_hz of body time.
        Without a tap (a plain frame hook) it taps the twin itself and reads its IMUs, which draws sensor
        noise: use Run(recorder=...) to log a walk without changing it."""
        if self._tap is None:
            if twin is None:
                raise RuntimeError("a Recorder without a twin logs through its tap: call tap(body) first")
            self._tap, self.started = Tap(twin), twin.now()
        t = self._tap.now()
        truth = jpeg = None
        if twin is not None:
            if self._truth is None or self._truth.twin is not twin:
                self._truth = Truth(twin)
            truth = self._truth.sample(self._sequencer)
            due = self._next_camera
            if self._period is not None and (due is None or t >= due - 1e-9):
                jpeg = self._photo(twin)  # on a fixed cadence; after a gap (a reset's clock) it starts afresh
                late = due is None or t - due > self._period
                self._next_camera = (t if late else due) + self._period
        stamp = self.start_ns + round((t - self.started) * 1e9)
        frame = sample(self._tap, stamp, self._sequencer, self._events, truth, jpeg)
        self._events = []
        for sink in list(self.sinks):
            try:
                sink.publish(frame)
            except RecordingStopped as stop:
                self._drop(sink, stop)
        self.frames += 1
        return frame

    def _drop(self, sink, stop):
        """A sink ended early: without it from now on; its line in `stopped` and to on_stop."""
        self.sinks.remove(sink)
        if not any(getattr(s, "camera", False) for s in self.sinks):
            self._period = None  # nobody left who wants the camera: no more rendering
        self.stopped.append(str(stop))
        if self.on_stop is not None:
            self.on_stop(str(stop))

    def _photo(self, twin):
        from flipwalker.sim.camera import encode_jpeg

        self._rendered = twin
        return encode_jpeg(twin.camera_frame(*CAMERA_SIZE))

    def close(self) -> None:
        """Close every sink (an MCAP file is readable only after this) and the camera's GL context. A sink
        whose last write fails ends as in a frame (RecordingStopped: `stopped`, on_stop); any other error of
        one is raised after the others are closed."""
        failed = None
        try:
            for sink in list(self.sinks):
                try:
                    sink.close()
                except RecordingStopped as stop:
                    self._drop(sink, stop)
                except Exception as error:
                    failed = failed or error
            if failed is not None:
                raise failed
        finally:
            if self._rendered is not None:
                self._rendered.close_cameras()


def open_recorder(mcap=None, csv=None, live_port: int | None = None, metadata: dict | None = None,
                  camera_hz: float = CAMERA_HZ, live_token: str | None = None, live_origins=(), rrd=None) -> Recorder:
    """A Recorder into an MCAP file, a CSV file, a Rerun .rrd file and/or a live server on 127.0.0.1:live_port
    (each optional; the live server's clients need live_token, None: a new one, and no Origin or an allowed one).
    RecordingError with one sentence when a sink cannot be opened; nothing is left open then."""
    wanted = [(kind, where) for kind, where in (("mcap", mcap), ("csv", csv), ("rrd", rrd), ("live", live_port))
              if where is not None]
    sinks = []
    try:
        for kind, where in wanted:
            sinks.append(_sink(kind, where, metadata, {"token": live_token, "origins": live_origins}))
    except BaseException:
        for sink in sinks:
            sink.close()
        raise
    return Recorder(sinks, camera_hz=camera_hz)


def _sink(kind, where, metadata, live):
    try:
        if kind == "mcap":
            from flipwalker.recording.mcap_log import McapLog

            return McapLog(where, metadata)
        if kind == "csv":
            from flipwalker.recording.csv_log import CsvLog

            return CsvLog(where)
        if kind == "rrd":
            from flipwalker.recording.rerun_log import RerunLog

            return RerunLog(where, metadata)
        from flipwalker.recording.live import LiveServer

        return LiveServer(where, **live)
    except ImportError as e:
        extra = "rerun-sdk (pip install 'flipwalker[rerun]')" if kind == "rrd" else \
            "foxglove-sdk and mcap (pip install 'flipwalker[log]')"
        raise RecordingError(f"logging needs {extra}: {e}") from None
    except (OSError, RuntimeError) as e:
        what = f"port {where}" if kind == "live" else str(where)
        raise RecordingError(f"cannot open {what}: {getattr(e, 'strerror', None) or e}") from None


__all__ = ["CAMERA_HZ", "Frame", "Recorder", "RecordingError", "RecordingStopped", "Tap", "open_recorder"]
