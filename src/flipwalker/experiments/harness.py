"""The harness every experiment runs on: a Twin with the shared gait ticked at the gait rate, the record
types results are made of, and the search for the highest height a run still manages.

A run is seeded (sensor noise and biases, stone layouts) and the same seed gives the same numbers bit for
bit. Progress callbacks are `progress(done, total)` (total None where a run goes on until a distance).
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from dataclasses import asdict, dataclass

from flipwalker import protocol
from flipwalker.design import transport
from flipwalker.design.params import MODEL_L, Design
from flipwalker.experiments.operator import Operator
from flipwalker.sim.loop import GaitLoop


STEP = {"cmd": "step", "direction": "forward"}  # the command every experiment walks by
STEP_TIMEOUT_S = 20.0  # body time a command may take before the experiment calls it failed
SEEDS = 5  # seeded tries behind a claim (a gap crossed, a step climbed from anywhere)...
CLAIM_SHARE = 0.8  # ...and the share of them that must succeed: 4 of 5


def needed(tries: int) -> int:
    """How many of `tries` seeded tries must succeed to carry a claim: CLAIM_SHARE of them (4 of 5)."""
    return math.ceil(CLAIM_SHARE * tries - 1e-9)


def holds(successes: int, tries: int) -> bool:
    """Whether `successes` of `tries` seeded tries carry a claim: at least needed(tries) of them."""
    return tries > 0 and successes >= needed(tries)


Z95 = 1.959963984540054  # the standard normal's two-sided 95 % quantile
T95 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228)  # Student's t, 1-10 degrees of freedom


def rate_interval(successes: int, tries: int) -> tuple:
    """(low, high): the Wilson score 95 % interval of a success rate (sound at 0 of n and n of n)."""
    if tries <= 0:
        return (0.0, 1.0)
    p, z2 = successes / tries, Z95 * Z95
    centre = (p + z2 / (2 * tries)) / (1 + z2 / tries)
    half = Z95 * math.sqrt(p * (1 - p) / tries + z2 / (4 * tries * tries)) / (1 + z2 / tries)
    return (max(0.0, centre - half), min(1.0, centre + half))


def of(successes: int, tries: int, what: str = "", level: str = " at 95 %") -> str:
    """'k of n what (low-high % at 95 %)': a seeded claim's rate with its Wilson interval (rate_interval); a
    line of many such rates names the level once and gives each `level=""`."""
    low, high = rate_interval(successes, tries)
    return f"{successes} of {tries}{' ' + what if what else ''} ({100 * low:.0f}-{100 * high:.0f} %{level})"


def mean_interval(values) -> tuple:
    """(mean, low, high): the mean of `values` and its 95 % interval (Student's t; a point for one value)."""
    values = list(values)
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return (mean, mean, mean)
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = (T95[n - 2] if n - 1 <= len(T95) else Z95) * sd / math.sqrt(n)
    return (mean, mean - half, mean + half)


def over_seeds(attempt, seeds, key: str) -> dict:
    """attempt(seed) (a Record) for each of `seeds`, as dicts under "tries", with how many succeeded by their
    `key` and whether that carries the claim (holds) as `key`."""
    tries = [attempt(s).as_dict() for s in seeds]
    wins = sum(t[key] for t in tries)
    return {key: holds(wins, len(tries)), "successes": wins, "seeds": list(seeds), "tries": tries}

_kept = threading.local()  # .on, and the last Run's .twin and the .world it shows (in this thread)


def keep_twins(on: bool = True):
    """From now on (in this thread), a Run on the same design and world as the one before rewinds that
    Run's Twin (Twin.reset(rewind=True), under 1 ms) instead of building one (about 20 ms for Model S): a
    sweep worker's seeds of one design. The run is the same bit for bit as on a new Twin. Asked again while
    on, it keeps the twin it has (a Dask worker thread asks at each task)."""
    if not (on and getattr(_kept, "on", False)):
        _kept.world = _kept.twin = None
    _kept.on = on


@dataclass(frozen=True)
class Conditions:
    """What a Run takes where it is not told: whether each seed draws its robot (sim.trials), the operator's
    wait between one command's end and the next in s (experiments.operator; 0: none, the robot's own
    capability), and the calibration profile that sets the mean robot (sim.profile; None: the datasheet's)."""

    spread: bool = False
    operator_s: float = 0.0
    profile: dict | None = None


_conditions = threading.local()  # .now: the Conditions of Runs in this thread


def conditions() -> Conditions:
    """The Conditions Runs in this thread take (under)."""
    return getattr(_conditions, "now", None) or Conditions()


@contextlib.contextmanager
def drawing():
    """Runs inside it draw each seed's robot (sim.trials), the rest of the Conditions in force kept: a claim
    made over seeds is then a rate of physical trials, not one robot's repeats with other sensor noise."""
    now = conditions()
    with under(Conditions(True, now.operator_s, now.profile)):
        yield


@contextlib.contextmanager
def under(now: Conditions):
    """Runs inside it (in this thread) take `now`: `flipwalker run --spread --operator S --calibration F NAME`
    sets them once for whichever experiment the command runs; the ones before come back after."""
    before, _conditions.now = conditions(), now
    try:
        yield now
    finally:
        _conditions.now = before


@contextlib.contextmanager
def reusing_twins():
    """keep_twins() for the runs inside it."""
    keep_twins(True)
    try:
        yield
    finally:
        keep_twins(False)


def _twin(design, terrain, seed, sensing, trial, profile):
    """A Twin for a Run: the kept one rewound where it shows the same world, else a new one (always, for a
    drawn robot: its model is its own)."""
    from flipwalker.sim import Twin
    from flipwalker.sim.terrain import terrain_xml

    if trial is not None or not getattr(_kept, "on", False):
        return Twin(design=design, terrain=terrain, seed=seed, sensing=sensing, trial=trial, profile=profile)
    world = (design, terrain_xml(terrain, seed), sensing, sorted((profile or {}).items()))
    if world != _kept.world:
        _kept.world, _kept.twin = world, Twin(design=design, terrain=terrain, seed=seed, sensing=sensing,
                                              profile=profile)
        return _kept.twin
    _kept.twin.terrain = terrain  # the same world, maybe from another Step or Ledge object
    _kept.twin.reset(seed, rewind=True)
    return _kept.twin


class Record:
    """A result that JSON can carry: every field, as a dict."""

    def as_dict(self) -> dict:
        return asdict(self)


class Run:
    """A Twin with the shared Sequencer, ticked at the gait rate; `frame_hook(twin)` sees every tick, and
    `gait` overrides the sequencer's settings (gait.settings.DEFAULTS, SI) for experiments on the gait,
    `sensing` is the Twin's (sim.body.SENSING), and `spread` makes the seed a physical trial: the robot's
    uncertain parameters drawn from their ranges (sim.trials; `trial` holds them), not the datasheet robot
    (None: as conditions() says, off unless set), `operator` is the operator's wait between one command's end
    and the next, s (experiments.operator; drawn per command where the robot is; None: as conditions() says,
    0 unless set; `operator_s` sums the waits), and the calibration profile is conditions()'s.

    A `recorder` (flipwalker.recording.Recorder) logs the run: the gait talks to the twin through its tap
    (so it logs the readings the gait got without drawing new sensor noise: the walk stays the same), and
    it hears of every command, every outcome and every tick."""

    def __init__(self, design: Design = MODEL_L, terrain="floor", seed: int = 0, frame_hook=None,
                 gait: dict | None = None, recorder=None, sensing: str = "robot", spread: bool | None = None,
                 operator: float | None = None):
        from flipwalker.gait.sequencer import Sequencer
        from flipwalker.gait.settings import DEFAULTS

        unknown = sorted(set(gait or {}) - set(DEFAULTS))
        if unknown:
            raise ValueError("unknown gait setting %s; known: %s" % (", ".join(unknown), ", ".join(sorted(DEFAULTS))))
        self.design, self.seed = design, seed
        from flipwalker.sim.profile import sequencer_settings
        from flipwalker.sim.trials import draw

        now = conditions()
        self.trial = draw(seed) if (now.spread if spread is None else spread) else None
        self.profile = now.profile
        self.twin = _twin(design, terrain, seed, sensing, self.trial, self.profile)
        pause = now.operator_s if operator is None else operator
        self.operator = Operator(pause, seed if self.trial is not None else None) if pause > 0 else None
        body = self.twin if recorder is None else recorder.tap(self.twin)
        self.sequencer = Sequencer(body, {**sequencer_settings(design, self.profile), **(gait or {})})
        self.hook, self.recorder = frame_hook, recorder  # an experiment may put its own hook in
        if recorder is not None:
            recorder.follow(self.sequencer)
        self.loop = GaitLoop(self.twin, [self.sequencer], hooks=[self._after])

    @property
    def operator_s(self) -> float:
        """The operator's waits so far, s (0 without one)."""
        return self.operator.waited if self.operator is not None else 0.0

    def _after(self, outcomes):
        """After each tick's step: the frame hook sees the twin, the recorder logs the tick."""
        if self.hook is not None:
            self.hook(self.twin)
        if self.recorder is not None:
            self.recorder.outcome(outcomes[0])
            self.recorder(self.twin)

    def tick(self):
        """One gait tick (sim.loop.GaitLoop); the sequencer's outcome, None while its command runs on."""
        return self.loop.tick()[0]

    def start(self, obj):
        """Hand one protocol command to the sequencer (the recorder notes it), after the operator's wait where
        a command came before it."""
        command = protocol.parse_command(obj)
        if self.operator is not None:
            self.operator.before_command(self.twin.now, self.tick)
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

    def settle(self, timeout=4.0):
        """Tick until both segments lie still; False if `timeout` s of body time pass first."""
        t0, est = self.twin.now(), self.sequencer.estimator
        while not (est.still["a"] and est.still["b"]):
            if self.twin.now() - t0 > timeout:
                return False
            self.tick()
        return True


@dataclass
class RunResult(Record):
    """What one measured run over the ground found. Distances m, energies J, times s."""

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
    idle_energy_j: float  # the paper's idle draw over the run: the rest went to the motors
    cost_of_transport: float
    sim_seconds: float
    wall_seconds: float
    max_joint_error_m: float
    outcome: str
    trial: dict | None = None  # the drawn robot's parameters (sim.trials), None for the datasheet robot
    operator_seconds: float = 0.0  # of sim_seconds, the operator's waits between commands (experiments.operator)


class Measured:
    """Where a run started: `result(...)` then measures what it did since."""

    def __init__(self, run: Run):
        self.run = run
        self.x0, self.t0, self.wall0 = run.twin.centroid()[0], run.twin.now(), time.perf_counter()
        self.e0 = run.twin.power.energy  # drawn before it (a stacked drive's flip onto the stack): not the run's

    def result(self, scenario: str, cycles: float, outcome: str) -> RunResult:
        run, twin, design = self.run, self.run.twin, self.run.design
        distance = twin.centroid()[0] - self.x0
        sim = twin.now() - self.t0
        energy = twin.power.energy - self.e0
        speed = distance / sim if sim > 0 else 0.0
        return RunResult(
            scenario=scenario, model=design.name, segment_length_m=design.segment_length, terrain=str(twin.terrain),
            mode=scenario, seed=run.seed, distance_m=distance,
            advance_per_cycle_m=distance / cycles if cycles else 0.0, speed_m_per_s=speed,
            speed_bl_per_s=speed / design.segment_length, flips_ok=run.sequencer.flips_ok,
            flips_failed=run.sequencer.flips_failed, energy_j=energy, idle_energy_j=design.idle_power * sim,
            cost_of_transport=transport.cost_of_transport(energy, design.mass, distance) if distance > 1e-6
            else float("inf"),
            sim_seconds=sim, wall_seconds=time.perf_counter() - self.wall0,
            max_joint_error_m=twin.max_joint_error, outcome=outcome, trial=run.trial,
            operator_seconds=run.operator_s)


PATIENCE = 2  # grid values in a row that must fail above a success before a search's scan stops


@dataclass
class Search:
    """What a search for the highest value a run still manages found: `best`, (x, result) of the highest
    success; `failed`, (x, result) of the lowest failure above it (of all, where nothing succeeded); either
    None where there is none; and every value `tried`, [(x, result)] in the order tried."""

    best: tuple | None
    failed: tuple | None
    tried: list

    def below(self) -> list:
        """The values under the best that failed, lowest first: windows the scan stepped over."""
        return sorted(x for x, r in self.tried if self.best is not None and x < self.best[0] and not r.climbed)


def highest(attempt, lo, hi, scan, resolution, patience=PATIENCE) -> Search:
    """The highest x from `lo` to `hi` at which attempt(x).climbed holds. A grid `scan` apart goes on past
    failures until `patience` values in a row have failed above a success (to `hi` while none has), so one
    failing low value cannot end it; then bisection between the highest success and the grid value above
    it, to `resolution`."""
    tried = []

    def one(x):
        tried.append((x, attempt(x)))
        return tried[-1]

    best, failed, misses, k = None, None, 0, 0
    while lo + k * scan <= hi + 1e-9 and not (best is not None and misses >= patience):
        x, r = one(min(lo + k * scan, hi))  # the last grid value may pass hi by a rounding: hi itself
        if r.climbed:
            best, failed, misses = (x, r), None, 0
        else:
            failed, misses = failed or (x, r), misses + 1
        k += 1
    while best is not None and failed is not None and failed[0] - best[0] > resolution + 1e-12:
        x, r = one(0.5 * (best[0] + failed[0]))
        best, failed = ((x, r), failed) if r.climbed else (best, (x, r))
    return Search(best, failed, tried)


def counted(run_one, progress):
    """run_one wrapped to keep every result and report progress(done, None) after each; (wrapped, results)."""
    runs = []

    def attempt(*args):
        r = run_one(*args)
        runs.append(r)
        if progress is not None:
            progress(len(runs), None)
        return r

    return attempt, runs
