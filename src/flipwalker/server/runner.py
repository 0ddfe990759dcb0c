"""The twin's control loop: physics in real time, the gait at protocol.GAIT_HZ, the cameras only while someone watches.

One thread runs the gait loop (sim.loop.GaitLoop, the loop every experiment runs: tick the controller, step
the physics one gait period) so that simulated time keeps up with the wall clock times `speed`; a second thread renders the cameras (their GL contexts live in
that thread) at most at `fps`, each only while a stream client watches it: the onboard camera, and the chase
camera (sim.views.ChaseCamera, a third-person view that follows segment a, at the onboard camera's size). Both hold `twin.lock`
while they touch MjData, and so does every call from the HTTP side, so the controller is never re-entered.

With a `recorder` (flipwalker.recording.Recorder: `serve --log/--foxglove`) the controller talks to the twin
through its tap, every gait tick is logged after the physics stepped, and each answered command and its final
outcome go on /commands (recording.served.CommandLog). The recorder renders its camera frames in the physics
thread, which closes it when it ends; a recorder that fails is dropped (the error shows in /api/twin) and
the twin runs on. A full disk ends the MCAP file cleanly (recording.mcap_log): its line, what the file holds
and the OS error, is /api/twin's recording_error and goes to stderr once; `recording` turns false when no
sink is left (a --foxglove live server goes on).

Over a sim.physics.World (`serve --robots N`, `build_world`) there is one runner per robot, each answering for
its own robot and rendering its own cameras; the first one's physics thread steps the World and ticks every
robot's controller (`crew`), and a reset is the World's, for all of them.
"""

import math
import sys
import threading
import time
from collections import deque

from flipwalker import protocol

MAX_LAG_S = 0.25  # simulated time the loop may fall behind before it stops trying to catch up
STALL_S = 2.0  # wall seconds without a physics step after which the twin counts as unhealthy
FAILING_TICKS = 10  # ticks failing in a row after which the twin counts as unhealthy
SEED_MAX = 2 ** 32 - 1
SIDE_BY_SIDE = 0.4  # m between the robots of `serve --robots N` (their widths are 75 mm: they do not meet)
CAMERAS = ("onboard", "chase")  # what /stream?camera= may name over the twin (the robot has only "onboard")


def jsonable(value):
    """Copy `value` with tuples as lists and non-finite floats as None, so JSON encoding cannot fail."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist"):  # a numpy scalar or array slipped through
        return jsonable(value.tolist())
    return value


def check_speed(speed):
    """Raise ValueError unless `speed` (simulated s per wall s) is in (0, 100]."""
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not 0.0 < speed <= 100.0:
        raise ValueError("speed must be in (0, 100], got %r" % (speed,))


def _controller(design, body, state, options, profile=None):
    """The shared Sequencer (with the gait settings `profile` names: sim.profile.sequencer_settings) and Controller
    over `body`, keeping what outlives a restart in `state` (None: memory only); the lease and the deadman run
    on the wall clock: the one who must show signs of life does."""
    from flipwalker.gait.controller import Controller
    from flipwalker.gait.sequencer import Sequencer
    from flipwalker.gait.store import FileStore
    from flipwalker.sim.profile import sequencer_settings

    store = FileStore(str(state)) if state else None
    return Controller(body, Sequencer(body, sequencer_settings(design, profile)), store=store,
                      clock=time.monotonic, **(options or {}))


class TwinRunner:
    """Runs `controller` over `twin` in a background thread; the HTTP app's only way to the twin."""

    def __init__(self, twin, controller, speed=1.0, fps=20.0, size=(320, 240), recorder=None):
        from flipwalker.sim.loop import GaitLoop

        check_speed(speed)
        self.twin, self.controller = twin, controller
        self.loop = GaitLoop(twin, [controller])  # the experiments' loop: the twin served is the twin measured
        self.leader, self.crew = self, [self]  # over a World: build_world sets these
        self.recorder = recorder
        self._commands = None
        if recorder is not None:
            from flipwalker.recording.served import CommandLog

            self._commands = CommandLog(recorder)
            recorder.on_stop = self._recording_stopped
        self.speed, self.fps, self.size = float(speed), float(fps), size
        self._stop = threading.Event()
        self._watchers = {camera: 0 for camera in CAMERAS}
        self._watch = threading.Condition()
        self._frames = {camera: (0, None) for camera in CAMERAS}  # (sequence number, JPEG bytes)
        self._frame_times = deque(maxlen=64)
        self._samples = deque(maxlen=400)  # (wall, sim) pairs for the real-time factor
        self.sim_time = 0.0
        self.errors = 0
        self.last_error = None
        self.camera_error = None
        self.recording_error = None
        self._threads = []
        self._stepped = time.perf_counter()  # wall time of the last physics step that went through
        self._failing = 0  # ticks failing in a row
        self.origin = self._origin()  # the odometry's origin in the world: twin's truth when it began

    def _origin(self):
        """Where the odometry starts in the world (recording.channels.odom_origin), from the truth now: at the
        start and at each reset, when the sequencer (its odometry) is new."""
        from flipwalker.recording.channels import odom_origin

        return odom_origin({s: self.twin.segment_pose(s) for s in protocol.SEGMENTS})

    @classmethod
    def build(cls, design, terrain="floor", seed=0, state=None, controller_options=None, recorder=None, profile=None,
              trial=None, **options):
        """A runner over a fresh Twin of `design` on `terrain`, with the shared Sequencer and Controller.

        state: path of the file that keeps the e-stop and the command ids across restarts (None: memory
        only). The lease and the deadman run on the wall clock: the one who must show signs of life does.
        controller_options: more Controller arguments (a test's short deadman, say). recorder: a Recorder
        that logs the run (module docstring). profile: the calibration the twin's robot is built on
        (sim.profile; None: the datasheet's); trial: the robot drawn around it (sim.trials.draw; None: the mean)."""
        check_speed(options.get("speed", 1.0))
        from flipwalker.sim.twin import Twin

        twin = Twin(design=design, terrain=terrain, seed=seed, trial=trial, profile=profile)
        body = twin if recorder is None else recorder.tap(twin)
        controller = _controller(design, body, state, controller_options, profile)
        if recorder is not None:
            recorder.follow(controller.sequencer)
        return cls(twin, controller, recorder=recorder, **options)

    @classmethod
    def build_world(cls, design, robots=2, terrain="floor", seed=0, state=None, controller_options=None,
                    profile=None, trials=None, **options):
        """One runner per robot of a new World of `robots` robots side by side SIDE_BY_SIDE m apart (robot i's
        controller keeps its e-stop and ids in `state` with "-r<i+1>" before the suffix, robot 1 in `state`)."""
        check_speed(options.get("speed", 1.0))
        from pathlib import Path

        from flipwalker.sim.physics import World

        world = World(design, terrain, seed, [(0.0, SIDE_BY_SIDE * i, 0.0) for i in range(robots)], trials=trials,
                      profile=profile)
        runners = []
        for i, robot in enumerate(world.robots):
            where = None if not state or i == 0 else Path(state).with_stem(Path(state).stem + "-r%d" % (i + 1))
            runners.append(cls(robot, _controller(design, robot, where or state, controller_options, profile),
                               **options))
        from flipwalker.sim.loop import GaitLoop

        runners[0].loop = GaitLoop(world, [runner.controller for runner in runners])  # the leader ticks all
        for runner in runners:
            runner.leader, runner.crew = runners[0], runners
        return runners

    # -- life cycle ---------------------------------------------------------------------------------
    def start(self):
        """Start the physics (the crew's leader only) and camera threads."""
        threads = ((self._physics, "twin-physics"),) if self.leader is self else ()
        for target, name in threads + ((self._camera, "twin-camera"),):
            thread = threading.Thread(target=target, name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        return self

    def close(self):
        """Stop both threads and wait for them."""
        self._stop.set()
        with self._watch:
            self._watch.notify_all()
        for thread in self._threads:
            thread.join(timeout=5.0)
        if not self._threads:
            self._stop_recording()  # never started: nothing rendered, so any thread may close it

    @property
    def alive(self):
        return bool(self._threads) and all(t.is_alive() for t in self._threads) and (
            self.leader is self or self.leader.alive)

    def trouble(self):
        """Why the twin cannot run commands now (its physics loop stopped, stalled, or failing), or None."""
        if self.leader is not self:
            return self.leader.trouble()
        if not self._threads:
            return "its loop has not started"
        if not self._threads[0].is_alive():
            return "its physics loop has stopped (%s)" % (self.last_error or "no error recorded")
        if self._failing >= FAILING_TICKS:
            return "its physics loop fails at every step: %s" % self.last_error
        idle = time.perf_counter() - self._stepped
        if idle > STALL_S:
            return "its physics loop has not stepped for %.1f s" % idle
        return None

    # -- the HTTP side ------------------------------------------------------------------------------
    def answer(self, obj, holder=None):
        """controller.answer under the twin lock: (HTTP status, record); never raises for bad input."""
        with self.twin.lock:
            status, record = self.controller.answer(obj, holder)
            if self._commands is not None:
                self._commands.answered(obj, record)
        return status, jsonable(record)

    def outcome(self, command_id):
        with self.twin.lock:
            return jsonable(self.controller.outcome(command_id))

    def telemetry(self):
        with self.twin.lock:
            return jsonable(self.controller.telemetry())

    def state(self):
        """Twin-only facts for tests, benchmarks and the panel: segment poses, the odometry's origin in the
        world and the truth in its frame (the pair's middle: the panel draws it beside the odometry's path),
        simulated time, real-time factor."""
        from flipwalker.recording.channels import in_odom

        with self.twin.lock:
            poses = {s: self.twin.segment_pose(s) for s in protocol.SEGMENTS}
            (position, (w, _, _, z)), true = self.origin, in_odom(self.origin, poses)
        lead = self.leader
        return jsonable({
            "sim_time": lead.sim_time,
            "speed": self.speed,
            "real_time_factor": lead.real_time_factor(),
            "camera_fps": self.camera_fps(),
            "watchers": sum(self._watchers.values()),
            "segments": {s: {"pos": list(p[0]), "quat": list(p[1])} for s, p in poses.items()},
            "odom_start": {"pos": list(position), "yaw": 2.0 * math.atan2(z, w)},
            "true_odom": {"x": true[0], "y": true[1]},
            "healthy": self.alive and self.trouble() is None and lead.real_time_factor() > 0.9 * self.speed,
            "trouble": self.trouble(),
            "errors": self.errors,
            "last_error": self.last_error,
            "camera_error": self.camera_error,
            "recording": self.recorder is not None,
            "recording_error": self.recording_error,
        })

    def reset(self, seed=None):
        """Stop all motion and put the twin back in its initial pose, its clock running on (Twin.reset
        keeps it). A seed outside 0..2**32-1 is a ValueError, raised before anything is touched."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX):
            raise ValueError("seed must be a whole number in 0..%d, got %r" % (SEED_MAX, seed))
        with self.twin.lock:
            for runner in self.crew:
                runner.controller.submit({"cmd": "stop"})
            self.leader.loop.physics.reset(seed=seed)
            for runner in self.crew:
                # a fresh sequencer: its estimator remembers which segment led when last seen flat, which the
                # reset has made false whenever the robot was stopped half way through a cycle
                old = runner.controller.sequencer
                runner.controller.sequencer = type(old)(runner.controller.body, old.settings)  # the tap too
                runner.origin = runner._origin()  # and a new odometry: it starts here
            recorder = self.recorder
            if recorder is not None:
                recorder.follow(self.controller.sequencer)

    def real_time_factor(self):
        """Simulated seconds per wall second over the last ~8 s (at speed 2 a loop that keeps up reads 2)."""
        samples = list(self._samples)
        if len(samples) < 2 or samples[-1][0] - samples[0][0] <= 0.0:
            return 0.0
        return (samples[-1][1] - samples[0][1]) / (samples[-1][0] - samples[0][0])

    def camera_fps(self):
        times = list(self._frame_times)
        if len(times) < 2 or time.perf_counter() - times[-1] > 1.0:
            return 0.0
        return (len(times) - 1) / (times[-1] - times[0])

    # -- camera frames for /stream --------------------------------------------------------------------
    def watch(self, camera="onboard"):
        """Register a stream client of `camera` (CAMERAS): it renders while at least one watches."""
        with self._watch:
            self._watchers[camera] += 1
            self._watch.notify_all()

    def unwatch(self, camera="onboard"):
        with self._watch:
            self._watchers[camera] = max(0, self._watchers[camera] - 1)

    def frame(self, camera="onboard"):
        """(sequence number, JPEG bytes or None) of `camera`'s newest frame."""
        return self._frames[camera]

    # -- threads ------------------------------------------------------------------------------------
    def _physics(self):
        from flipwalker.sim import SimulationError

        dt = self.loop.period
        wall0 = time.perf_counter()
        behind = 0.0  # simulated time given up because the loop could not keep up
        try:
            while not self._stop.is_set():
                wall = time.perf_counter()
                target = (wall - wall0) * self.speed - behind
                if target - self.sim_time > MAX_LAG_S:
                    behind += target - self.sim_time - MAX_LAG_S
                if self.sim_time + dt > target:
                    self._stop.wait((self.sim_time + dt - target) / self.speed)
                    continue
                try:
                    self._tick(SimulationError)
                except BaseException as error:  # the loop ends (SystemExit, MemoryError...): trouble() says why
                    self._record("physics loop ended: %s: %s" % (type(error).__name__, error))
                    raise
                self.sim_time += dt
                self._samples.append((time.perf_counter(), self.sim_time))
        finally:
            self._stop_recording()  # in this thread: the recorder's camera context was made here

    def _tick(self, SimulationError):
        try:
            with self.twin.lock:
                self.loop.tick()
                if self.recorder is not None:
                    self._log_tick()
            self._failing = 0
            self._stepped = time.perf_counter()
        except SimulationError as error:  # diverged: stop, start again from the initial pose
            self._record("simulation reset after: %s" % error)
            self.reset()
            self._stepped = time.perf_counter()
        except Exception as error:  # a bug below must not kill the loop; it shows in /api/twin
            self._failing += 1
            self._record("%s: %s" % (type(error).__name__, error))
            self._stop.wait(0.05)

    def _log_tick(self):
        """This tick into the recording (under the lock); a recorder that fails is dropped, the twin runs on."""
        try:
            self._commands.poll(self.controller.outcome)
            self.recorder(self.twin)
        except Exception as error:
            self.recording_error = "recording stopped: %s: %s" % (type(error).__name__, error)
            self._stop_recording()
            return
        if not self.recorder.sinks:  # each one ended on a full disk (_recording_stopped said so)
            self._stop_recording()

    def _recording_stopped(self, line):
        """A sink ended early (a full disk): its line, what the file holds and why, in /api/twin and on stderr."""
        self.recording_error = line if self.recording_error is None else self.recording_error + "; " + line
        print("warning: " + line, file=sys.stderr, flush=True)

    def _stop_recording(self):
        recorder, self.recorder = self.recorder, None
        if recorder is not None:
            try:
                recorder.close()
            except Exception as error:
                self.recording_error = self.recording_error or "recording not closed: %s" % (error,)

    def _record(self, text):
        self.errors += 1
        self.last_error = text

    def _camera(self):
        from flipwalker.sim.camera import encode_jpeg

        width, height = self.size
        period = 1.0 / self.fps
        chase = None
        try:
            while not self._stop.is_set():
                with self._watch:
                    while not any(self._watchers.values()) and not self._stop.is_set():
                        self._watch.wait()
                    watched = [camera for camera in CAMERAS if self._watchers[camera]]
                started = time.perf_counter()
                try:
                    for camera in watched:
                        if camera == "chase":
                            if chase is None:
                                from flipwalker.sim.views import ChaseCamera

                                chase = ChaseCamera(self.twin, width, height, lean=True)
                            picture = chase.frame()
                        else:
                            picture = self.twin.camera_frame(width, height)
                        sequence = self._frames[camera][0] + 1
                        self._frames[camera] = (sequence, encode_jpeg(picture))
                except Exception as error:  # no GL here: the stream says so instead of hanging
                    self.camera_error = "%s: %s" % (type(error).__name__, error)
                    self._stop.wait(1.0)
                    continue
                self._frame_times.append(time.perf_counter())
                self._stop.wait(max(0.0, period - (time.perf_counter() - started)))
        finally:
            if chase is not None:
                chase.close()
            self.twin.close_cameras()
