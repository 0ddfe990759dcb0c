"""Replaying a recording: the commands it gave, and what its IMUs and its cell read while each ran, given to
the twin of a calibration profile and compared feature by feature (`flipwalker calibrate --to FILE.mcap`).

A Trace is what both sides share: the gait ticks (time, the larger of the two gyros' rates, the cell's current)
and the commands (start, end, the command, its outcome), times from the recording's start. `from_mcap` reads
one from an MCAP that `flipwalker run --log` or `flipwalker serve [--robot URL] --log` wrote; `replay` gives
the same commands to a twin at the same moments (a command after one that ended waits the recorded gap; a
drive that superseded the one before starts at its recorded time) and records the twin the same way.

The features are per flip (a `step` command that ended done): its duration, its peak gyro rate, the cell's
mean current over it, and the gyro trace itself (the RMS difference of the two traces from each flip's start,
relative to the recording's RMS); and the cell's mean current while driving. The recording's first half of
flips (and every drive) is what the fit matches; the second half is held out, declared before the fit and
compared only after it. Each feature's tolerance is what the recording resolves (a 20 ms tick of a 0.8 s
flip is 2.5 %; the INA226's current LSB and the IMU's noise are finer), so the loss counts a residual the
size of that resolution as one.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

from flipwalker import protocol
from flipwalker.experiments.spec import Refused

FEATURES = {  # name: (label, unit, tolerance relative to the recording's value)
    "flip_s": ("a flip's duration", "s", 0.03),
    "flip_peak_rad_s": ("a flip's peak gyro rate", "rad/s", 0.03),
    "flip_amps": ("the cell's mean current in a flip", "A", 0.03),
    "drive_amps": ("the cell's mean current while driving", "A", 0.03),
    "flip_trace": ("the gyro traces' RMS difference in a flip, of the recording's RMS", "", 0.10),
}
PARTS = ("fit", "held_out")
UNMEASURED = 100.0  # what a feature the replay could not measure (a flip that failed) adds to the loss
TAIL_S = 2.0  # at most this much of the recording after its last command is replayed


class RecordingError(Refused):
    """A recording that cannot be replayed, in one sentence."""


@dataclass
class Trace:
    """Ticks (t s, gyro rad/s, cell A) and commands (start s, end s or None, command dict, outcome) of one run;
    the model, terrain and seed it ran on where the recording says (a twin's run does)."""

    ticks: list = field(default_factory=list)
    commands: list = field(default_factory=list)
    model: str = "L"
    terrain: str = "floor"
    seed: int = 0


def _command(text: str):
    """The protocol command of a /commands line '#12 step direction=forward', or None for an outcome line."""
    head, _, rest = text.partition(" ")
    if not head.startswith("#") or ":" in text:
        return None
    name, *args = rest.split()
    obj = {"cmd": name}
    for arg in args:
        key, _, value = arg.partition("=")
        try:
            obj[key] = float(value)
        except ValueError:
            obj[key] = value
    return {k: v for k, v in protocol.parse_command(obj).items() if v is not None}  # checked, no lease


def _outcome(text: str):
    """'done', 'superseded' or 'failed: ...' of an outcome line '#12 step: done', or None."""
    head, _, rest = text.partition(": ")
    if not head.startswith("#") or not rest:
        return None
    return "superseded" if rest.startswith("superseded") else rest


class Builder:
    """Collects ticks and command lines in time order into a Trace."""

    def __init__(self, period: float):
        self.trace, self._period, self._t0, self._open = Trace(), period, None, None

    def tick(self, t: float, gyro: float, amps: float, lines=()):
        if self._t0 is None:
            self._t0 = t - self._period  # the first tick ends the recording's first period
        t = round(t - self._t0, 6)  # to the microsecond: a recording's float stamps and the twin's clock agree
        for text in lines:
            self.line(t, text)
        self.trace.ticks.append((t, gyro, amps))

    def line(self, t: float, text: str):
        outcome = _outcome(text)
        if outcome is not None and self._open is not None:
            self.trace.commands[self._open][1:4:2] = [t, outcome]
            self._open = None
            return
        try:
            command = _command(text)
        except protocol.ProtocolError:
            command = None
        if command is not None:  # given before the tick that logs it, at the end of the one before
            self.trace.commands.append([max(0.0, t - self._period), None, command, None])
            self._open = len(self.trace.commands) - 1


def _gyro(rates_a, rates_b) -> float:
    return max(math.sqrt(sum(x * x for x in rates_a)), math.sqrt(sum(x * x for x in rates_b)))


class Frames:
    """A Recorder sink that keeps the Trace of what it is given (recording.Recorder's frames)."""

    camera = False

    def __init__(self):
        self.builder = Builder(1.0 / protocol.GAIT_HZ)

    def publish(self, frame):
        self.builder.tick(frame.time, _gyro(frame.imu["a"][1], frame.imu["b"][1]), frame.battery[1],
                          [text for _, text in frame.events])

    def close(self):
        pass


def from_mcap(path) -> Trace:
    """The Trace of an MCAP recording (its /imu/a, /imu/b, /battery and /commands topics)."""
    try:
        from mcap.reader import make_reader
        from mcap_protobuf.decoder import DecoderFactory
    except ImportError as e:
        raise RecordingError(f"reading {path} needs the [calibrate] extra ({e})") from None
    latest, lines, rows, decode = {}, [], [], {}  # log times in ns
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            f.seek(0)
            for schema, channel, message in make_reader(f).iter_messages(
                    topics=["/imu/a", "/imu/b", "/battery", "/commands"], log_time_order=True):
                if channel.topic == "/commands":  # foxglove.Log, protobuf
                    if channel.id not in decode:
                        decode[channel.id] = DecoderFactory().decoder_for(channel.message_encoding, schema)
                    lines.append((message.log_time, decode[channel.id](message.data).message))
                    continue
                latest[channel.topic] = json.loads(message.data)
                if channel.topic == "/battery" and len(latest) == 3:
                    rows.append((message.log_time, dict(latest)))
    except OSError as e:
        raise RecordingError(f"{path}: {e.strerror or e}") from None
    except Exception as e:  # noqa: BLE001 - mcap raises its own errors for a file that is not one
        raise RecordingError(f"{path}: not a readable MCAP recording ({type(e).__name__}: {e})") from None
    return _trace(rows, lines, meta.get("flipwalker", {}), path)


def _trace(rows, lines, meta: dict, path) -> Trace:
    """The Trace of (log time ns, {topic: payload}) rows and (log time ns, text) command lines (a line goes
    with the tick logged at its time or next); refused without a step or drive command."""
    builder = Builder(1.0 / protocol.GAIT_HZ)
    at = 0
    for t_ns, latest in rows:
        here = []
        while at < len(lines) and lines[at][0] <= t_ns:
            here.append(lines[at][1])
            at += 1
        t = t_ns * 1e-9
        rates = [[latest[f"/imu/{s}"]["gyro"][k] for k in "xyz"] for s in "ab"]
        amps = latest["/battery"]["current"]
        if None in rates[0] + rates[1] or amps is None:  # a robot's telemetry was silent then
            continue
        builder.tick(t, _gyro(*rates), amps, here)
    trace = builder.trace
    trace.model = meta.get("model", "L") if meta.get("model") in ("L", "S") else "L"
    trace.terrain = meta.get("terrain", "floor") or "floor"
    trace.seed = int(meta["seed"]) if str(meta.get("seed", "")).isdigit() else 0
    if not any(c[2]["cmd"] in ("step", "drive") for c in trace.commands):
        raise RecordingError(f"{path}: the recording gives no step or drive command to fit (its /commands "
                             "topic is empty or missing)")
    return trace


def replay(trace: Trace, design) -> Trace:
    """`trace`'s commands given to a twin of `design` on its terrain and seed, at its moments, under the
    conditions in force (experiments.harness.under: the profile); the Trace the twin's run records."""
    from flipwalker.experiments.harness import STEP_TIMEOUT_S, Run
    from flipwalker.recording import Recorder

    frames = Frames()
    run = Run(design, trace.terrain, trace.seed, recorder=Recorder([frames], camera_hz=0), operator=0.0)
    t0, state = run.twin.now(), {"running": False}

    def tick_for(seconds, only_while_running=False):
        end = run.twin.now() + seconds
        while run.twin.now() < end - 1e-9 and (state["running"] or not only_while_running):
            if run.tick() is not None:
                state["running"] = False

    previous = None
    for start, end, command, outcome in trace.commands:
        if previous is not None and previous[1] is not None and previous[3] != "superseded":
            tick_for(STEP_TIMEOUT_S, only_while_running=True)  # the one before ends first, then the recorded gap
            tick_for(max(0.0, start - previous[1]))
        else:
            tick_for(start - (run.twin.now() - t0))
        run.start(command)
        state["running"], previous = True, (start, end, command, outcome)
    tick_for(STEP_TIMEOUT_S, only_while_running=True)
    last = max([t for t, _, _ in trace.ticks] or [0.0])
    tick_for(min(last - (previous[1] or last) if previous else 0.0, TAIL_S))
    return frames.builder.trace


def _flips(trace: Trace) -> list:
    """(duration s, [(t - start, gyro, amps)]) of each flip that ended done."""
    out = []
    for start, end, command, outcome in trace.commands:
        if command["cmd"] == "step" and outcome == protocol.DONE:
            out.append((end - start, [(t - start, g, a) for t, g, a in trace.ticks if start < t <= end + 1e-9]))
    return out


def _mean(values):
    values = list(values)
    return sum(values) / len(values) if values else None


def _drive_amps(trace: Trace):
    spans = [(s, e) for s, e, c, o in trace.commands if c["cmd"] == "drive" and e is not None]
    return _mean(a for t, _, a in trace.ticks if any(s < t <= e + 1e-9 for s, e in spans))


def _trace_rms(flips, theirs) -> float | None:
    """The RMS difference of the gyro traces flip by flip from each start, over the recording's RMS."""
    diff = ref = 0.0
    for (_, mine), (_, recorded) in zip(flips, theirs):
        for (_, g, _), (_, r, _) in zip(mine, recorded):
            diff += (g - r) ** 2
            ref += r * r
    return math.sqrt(diff / ref) if ref > 0 else None


def features(trace: Trace, recorded: Trace | None = None) -> dict:
    """{part: {feature: value or None}}: the flips of the first half ("fit", with every drive) and of the
    second ("held_out"); the trace difference against `recorded` (None: against itself, 0)."""
    flips = _flips(trace)
    theirs = flips if recorded is None else _flips(recorded)
    half = (len(theirs) + 1) // 2
    out = {}
    for part, mine, ref in (("fit", flips[:half], theirs[:half]), ("held_out", flips[half:], theirs[half:])):
        out[part] = {
            "flip_s": _mean(d for d, _ in mine),
            "flip_peak_rad_s": _mean(max(g for _, g, _ in s) for _, s in mine if s),
            "flip_amps": _mean(_mean(a for _, _, a in s) for _, s in mine if s),
            "drive_amps": _drive_amps(trace) if part == "fit" else None,
            "flip_trace": _trace_rms(mine, ref) if len(mine) == len(ref) and ref else None,
        }
    return out


def residual(name: str, value, goal):
    """value against the recording's goal, relative (flip_trace: already relative to it); None unmeasured."""
    if value is None:
        return None
    return value if name == "flip_trace" else value / goal - 1.0


def loss(measured: dict, goals: dict) -> float:
    """The sum over the goals' measured features of the squared residual in tolerances; a feature the
    recording has and the replay lacks counts UNMEASURED."""
    total = 0.0
    for name, goal in goals.items():
        if goal is None:
            continue
        r = residual(name, measured.get(name), goal)
        total += UNMEASURED if r is None else (r / FEATURES[name][2]) ** 2
    return total
