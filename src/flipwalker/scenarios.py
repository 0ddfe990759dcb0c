"""Floor 4: the paper's experiments as named, seeded, measured runs over the Twin and the shared gait.

`run_flip` flip-walks a number of cycles (or until a distance), `run_drive` drives a distance; both report
what Section IV measures (speed in body lengths per second, cost of transport eq. (17), energy from the
power model) plus what the twin knows (flips, joint error, simulated and wall time). The same seed gives
the same numbers bit for bit.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

from flipwalker import protocol
from flipwalker.design import transport
from flipwalker.design.params import MODEL_L, PRESETS, Design
from flipwalker.gait import GAIT_DT  # s per gait tick, defined once on the gait's floor


class Record:
    """A result that JSON can carry: every field, as a dict."""

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class RunResult(Record):
    """What one measured run found. Distances m, energies J, times s."""

    scenario: str
    model: str
    segment_length_m: float
    terrain: str
    mode: str
    seed: int
    distance_m: float
    advance_per_cycle_m: float
    speed_m_per_s: float
    speed_bl_per_s: float
    flips_ok: int
    flips_failed: int
    energy_j: float
    cost_of_transport: float
    sim_seconds: float
    wall_seconds: float
    max_joint_error_m: float
    outcome: str


class Run:
    """A Twin with the shared Sequencer, ticked at the gait rate; `frame_hook(twin)` sees every tick, and
    `gait` overrides the sequencer's settings (gait.sequencer.DEFAULTS, SI) for experiments on the gait.

    A `recorder` (flipwalker.recording.Recorder) logs the run: the gait talks to the twin through its tap
    (so it logs the readings the gait got without drawing new sensor noise: the walk stays the same), and
    it hears of every command, every outcome and every tick."""

    def __init__(self, design: Design = MODEL_L, terrain: str = "floor", seed: int = 0, frame_hook=None,
                 gait: dict | None = None, recorder=None):
        from flipwalker.gait.sequencer import DEFAULTS, Sequencer
        from flipwalker.sim import Twin, sequencer_geometry

        unknown = sorted(set(gait or {}) - set(DEFAULTS))
        if unknown:
            raise ValueError("unknown gait setting %s; known: %s" % (", ".join(unknown), ", ".join(sorted(DEFAULTS))))
        self.design, self.seed = design, seed
        self.twin = Twin(design=design, terrain=terrain, seed=seed)
        body = self.twin if recorder is None else recorder.tap(self.twin)
        self.sequencer = Sequencer(body, geometry={**sequencer_geometry(design), **(gait or {})})
        self.hook, self.recorder = frame_hook, recorder
        if recorder is not None:
            recorder.follow(self.sequencer)
        self.steps_per_tick = self.twin.steps_in(GAIT_DT)

    def tick(self):
        outcome = self.sequencer.tick()
        self.twin.step(self.steps_per_tick)
        if self.hook is not None:
            self.hook(self.twin)
        if self.recorder is not None:
            self.recorder.outcome(outcome)
            self.recorder(self.twin)
        return outcome

    def start(self, obj):
        """Hand one protocol command to the sequencer (the recorder notes it)."""
        command = protocol.parse_command(obj)
        if self.recorder is not None:
            self.recorder.command(command)
        self.sequencer.start(command)

    def command(self, obj, timeout):
        """Run one protocol command to its outcome (or `timeout` s of body time); returns the outcome."""
        self.start(obj)
        end = self.twin.now() + timeout
        while self.twin.now() < end:
            outcome = self.tick()
            if outcome is not None:
                return outcome
        self.sequencer.halt()
        outcome = "failed: timeout after %.1f s" % timeout
        if self.recorder is not None:
            self.recorder.outcome(outcome)
        return outcome


def _result(run: Run, scenario, mode, x0, t0, wall0, cycles, outcome) -> RunResult:
    twin, design = run.twin, run.design
    distance = twin.centroid()[0] - x0
    sim = twin.now() - t0
    energy = twin.power.energy
    speed = distance / sim if sim > 0 else 0.0
    return RunResult(
        scenario=scenario, model=design.name, segment_length_m=design.segment_length, terrain=str(twin.terrain),
        mode=mode, seed=run.seed, distance_m=distance,
        advance_per_cycle_m=distance / cycles if cycles else 0.0, speed_m_per_s=speed,
        speed_bl_per_s=speed / design.segment_length, flips_ok=run.sequencer.flips_ok,
        flips_failed=run.sequencer.flips_failed, energy_j=energy,
        cost_of_transport=transport.cost_of_transport(energy, design.mass, distance) if distance > 1e-6
        else float("inf"),
        sim_seconds=sim, wall_seconds=time.perf_counter() - wall0,
        max_joint_error_m=twin.max_joint_error, outcome=outcome)


def run_flip(design: Design = MODEL_L, cycles: int = 4, seed: int = 0, terrain: str = "floor",
             distance: float | None = None, frame_hook=None, progress=None, gait: dict | None = None,
             recorder=None) -> RunResult:
    """Flip-walk `cycles` full cycles (or until `distance` m); progress(done, total) after each flip."""
    run = Run(design, terrain, seed, frame_hook, gait, recorder)
    x0, t0, wall0 = run.twin.centroid()[0], run.twin.now(), time.perf_counter()
    outcome, flips, total = protocol.DONE, 0, 4 * cycles
    while (distance is None and flips < total) or (distance is not None and run.twin.centroid()[0] - x0 < distance):
        outcome = run.command({"cmd": "step", "direction": "forward"}, timeout=20.0)
        flips += 1
        if progress is not None:
            progress(flips, total if distance is None else None)
        if outcome != protocol.DONE:
            break
    return _result(run, "flip", "flip", x0, t0, wall0, flips / 4.0, outcome)


def run_drive(design: Design = MODEL_L, distance: float = 2.5, seed: int = 0, terrain: str = "floor",
              duty: float = 1.0, frame_hook=None, progress=None, timeout: float = 60.0, recorder=None) -> RunResult:
    """Drive straight at `duty` until the robot has covered `distance` m, refreshing like the panel."""
    run = Run(design, terrain, seed, frame_hook, recorder=recorder)
    twin = run.twin
    x0, t0, wall0 = twin.centroid()[0], twin.now(), time.perf_counter()
    outcome = protocol.DONE
    drive = {"cmd": "drive", "left": duty, "right": duty, "duration": 0.5}
    run.start(drive)
    refresh = twin.now()
    while twin.centroid()[0] - x0 < distance:
        if twin.now() - t0 > timeout:
            outcome = "failed: did not cover %.2f m in %.0f s" % (distance, timeout)
            break
        if twin.now() - refresh >= 0.25:  # refresh before the deadman, as the panel does
            run.start(drive)
            refresh = twin.now()
        run.tick()
        if progress is not None:
            progress(min(distance, twin.centroid()[0] - x0), distance)
    run.sequencer.halt()
    return _result(run, "drive", "drive", x0, t0, wall0, 0, outcome)


def cost_of_transport(design: Design = MODEL_L, seed: int = 0, distance: float = transport.PAPER_DISTANCE) -> dict:
    """The twin's predicted CoT flipping and driving over `distance`, beside the paper's measurement.

    The paper measured Model L only, so its figures (design.transport.PAPER_COT at Table 1's Model L
    speeds) stand beside whichever design runs. A prediction: the power model holds datasheet values and
    the paper's idle draw only, nothing fitted.
    """
    trial = PRESETS["L"].trial
    paper = {"flip": (transport.PAPER_COT["flipping"], trial.flip_speed_bl_per_s),
             "drive": (transport.PAPER_COT["driving"], trial.drive_speed_bl_per_s)}
    out = {}
    for mode, run in (("flip", run_flip(design, seed=seed, distance=distance)),
                      ("drive", run_drive(design, distance=distance, seed=seed))):
        paper_cot, paper_speed = paper[mode]
        idle = design.idle_power * run.sim_seconds
        out[mode] = {"model": design.name, "segment_length_m": design.segment_length,
                     "twin_cot": run.cost_of_transport, "paper_cot": paper_cot,
                     "gap": run.cost_of_transport / paper_cot - 1.0,
                     "twin_speed_bl_per_s": run.speed_bl_per_s, "paper_speed_bl_per_s": paper_speed,
                     "energy_j": run.energy_j, "idle_energy_j": idle, "motor_energy_j": run.energy_j - idle,
                     "sim_seconds": run.sim_seconds, "distance_m": run.distance_m, "outcome": run.outcome}
    return out
