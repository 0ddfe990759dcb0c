"""The fit: Optuna proposes calibration profiles, the sweep engines measure each (one point a profile: the
paper's targets, or a replay of a recording; calibration.goals), and the goal's loss scores it.

- The engine is Optuna's TPE (multivariate, a constant liar so a batch of `workers` proposals spreads out),
  asked a batch at a time: local processes or Dask measure the batch. The study can live in a journal file
  (`study`): a fit stopped part-way goes on from its last finished trial, and refuses other goals.
- Every factor stays inside its range (sim.profile.FACTORS); factors not freed stay at `fixed` (or 1).
- The first trial is the datasheet twin, so the fit reports how far it moved from it.
- Honest fitting: what is held out (the paper's held-out targets, a recording's second half of flips) is
  declared before the fit and only compared after it, on the best profile (the paper's over `check_seeds`
  drawn robots); its errors stand apart. `spread` is each factor's range among the fits within SPREAD_LOSS
  of the best: what the measurements cannot pin down.
- What is fitted is the mean robot (sim.profile's), or with `robots` the mean over that many drawn robots
  (sim.trials), seeded after the check's so the check's robots stay unseen: where a figure turns on a
  threshold (the swept climb's coast, docs/calibration.md), the mean robot can sit on one side of it while most
  drawn robots fall on the other, and the issue's figures are the drawn robots'.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from flipwalker.calibration.goals import CalibrationError, TargetGoals
from flipwalker.experiments.harness import holds
from flipwalker.experiments.targets import TARGET, TARGETS
from flipwalker.sim.profile import DATASHEET, FACTORS, MECHANISMS

FAILED_LOSS = 1e4  # a profile whose point did not run (diverged, invalid): the worst score, not a crash
SPREAD_LOSS = 1.0  # a fit within this much loss of the best is as good as the data can tell
IDENTIFIED = 0.10  # a factor whose spread among the near-best fits is within +-10 % of its value is pinned down,
MIN_NEAR = 3  # ...where at least this many fits are near the best (one fit alone has no spread to read)

__all__ = ["CalibrationError", "Fit", "check", "fit"]


@dataclass
class Fit:
    """What a fit found: the best profile (every factor), its loss and fit targets, the held-out check over
    drawn robots, each factor's spread among the near-best fits, and every trial."""

    to: dict
    source: str
    free: list
    factors: dict
    loss: float
    datasheet_loss: float | None
    measured: dict
    kind: str = "targets"  # the goals': "targets" (the paper's or measured) or "recording"
    rows: dict = field(default_factory=dict)  # figure -> how the best profile stands against its goal
    check: dict = field(default_factory=dict)  # held out: figure -> {"values", "mean", "goal", "residual", "met"}
    spread: dict = field(default_factory=dict)  # factor -> [low, high]
    identified: list = field(default_factory=list)  # the free factors the spread pins within IDENTIFIED
    pareto: list = field(default_factory=list)  # multi-objective: the front, {"number", "factors", "loss", "objectives"}
    trials: list = field(default_factory=list)  # {"number", "factors", "loss", "measured"}
    robots: list = field(default_factory=list)  # the drawn robots' seeds each profile was fitted over ([]: the mean robot)

    def profile(self, name: str, versions: dict) -> dict:
        """The profile JSON `run --calibration FILE` reads ("factors") with everything the fit found, and the
        physics step it was fitted at (it runs only at that step: sim.profile.load)."""
        from flipwalker.sim import model

        return {"name": name, "fitted_to": self.source, "kind": self.kind, "factors": self.factors,
                "free": self.free, "loss": self.loss, "datasheet_loss": self.datasheet_loss, "targets": self.rows,
                "check": self.check, "spread": self.spread, "identified": self.identified, "pareto": self.pareto,
                "trials": len(self.trials), "fit_robots": self.robots, "versions": versions,
                "physics_step_s": model.TIMESTEP}

    def as_dict(self) -> dict:
        return asdict(self)


def _measure(points, workers, scheduler) -> dict:
    """{point key: its row}, the points measured on local processes (`workers`) or Dask (`scheduler`)."""
    from flipwalker.sweeps import engines

    rows = {}

    def keep(row):
        rows[row["key"]] = row

    if scheduler is not None:
        engines.dask(points, keep, scheduler, workers)
    else:
        engines.local(points, keep, workers)
    return rows


def fitted_robots(seed: int, check_seeds: int, robots: int) -> tuple:
    """The seeds of the drawn robots each profile is fitted over: `robots` of them after the check's seeds
    (seed .. seed + check_seeds - 1), none where `robots` is 0 (the mean robot)."""
    start = seed + check_seeds
    return tuple(range(start, start + robots))


def pooled(rows: list) -> dict | None:
    """One profile's row from its drawn robots' rows: each figure their mean, None where any robot's is None
    (as the mean robot's failed run counts); None where a robot's run did not measure at all."""
    if not rows or any(r is None or r["status"] != "ok" for r in rows):
        return None
    out = dict(rows[0])
    for name in (n for n in TARGET if n in out):
        values = [r.get(name) for r in rows]
        out[name] = None if any(v is None for v in values) else sum(values) / len(values)
    return out


def _study(path, seed: int, to: dict, free: list, objectives: list, robots: tuple = (), declared=None):
    """The Optuna study, from the journal at `path` if there is one (its goals must be these): one objective
    (the loss), or one per group of `objectives` (multi-objective TPE: its Pareto front)."""
    import optuna
    from optuna.samplers import TPESampler

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = None
    if path is not None:
        from optuna.storages import JournalStorage
        from optuna.storages.journal import JournalFileBackend

        storage = JournalStorage(JournalFileBackend(str(path)))
    sampler = TPESampler(seed=seed, multivariate=True, constant_liar=True, n_startup_trials=8)
    study = optuna.create_study(study_name="flipwalker-calibrate", storage=storage, sampler=sampler,
                                directions=["minimize"] * max(1, len(objectives)), load_if_exists=True)
    asked = {"to": to, "free": free, "objectives": objectives, **({"robots": list(robots)} if robots else {}),
             **({"fit": list(declared)} if declared else {})}
    if "asked" in study.user_attrs and study.user_attrs["asked"] != asked:
        raise CalibrationError(f"the study in {path} fitted other goals or factors: give another --study, or "
                               "delete it to start over")
    study.set_user_attr("asked", asked)
    return study


def fit(goal, free=None, fixed: dict | None = None, trials: int = 60, workers: int = 2,
        scheduler: str | None = None, study=None, seed: int = 0, check_seeds: int = 5, progress=None,
        multi: bool = False, robots: int = 0) -> Fit:
    """Fit the factors named in `free` (default: all) to `goal` (calibration.goals); progress(done, total)
    after each trial, then after the held-out check (done past total). The rest stay at `fixed` (default 1).
    `multi`: one objective per group of the goal's figures (goal.groups(): where they conflict, the fit
    keeps its Pareto front; the profile is the front's lowest total loss) instead of their one sum. `robots`:
    fit the mean over that many drawn robots (fitted_robots) instead of the mean robot (the paper's targets only)."""
    import optuna

    free = [f.name for f in FACTORS] if free is None else list(free)
    known = [f.name for f in FACTORS + MECHANISMS]
    unknown = sorted(set(free) - set(known))
    if unknown or not free:
        raise CalibrationError(f"factors {', '.join(unknown) or '(none)'}: choose from {', '.join(known)}")
    base = {**DATASHEET, **(fixed or {})}
    ranges = {f.name: optuna.distributions.FloatDistribution(f.low, f.high) for f in FACTORS + MECHANISMS
              if f.name in free}
    if robots and not isinstance(goal, TargetGoals):
        raise CalibrationError("--fit-robots fits the paper's targets (or measured ones) over drawn robots; a "
                               "recording is one robot's: fit it without")
    drawn = fitted_robots(seed, check_seeds, robots)
    objectives = list(goal.groups()) if multi else []
    st = _study(study, seed, goal.to, free, objectives, drawn, goal.declared)
    if not st.trials:
        st.enqueue_trial({k: base[k] for k in free if k in base})  # the datasheet twin (or the fixed base)
        # first; a freed mechanism has no "off" in its range, so that first trial draws it
    total = max(trials, len(st.trials))
    while _finished(st) < trials:
        batch = [st.ask(ranges) for _ in range(min(workers, trials - _finished(st)))]
        profiles = [{**base, **t.params} for t in batch]
        points = goal.points(profiles, seed, seeds=drawn, spread=True) if drawn else goal.points(profiles, seed)
        rows = _measure(points, workers, scheduler)
        each = len(drawn) or 1
        for i, t in enumerate(batch):
            row = pooled([rows.get(p.key) for p in points[i * each:(i + 1) * each]])
            if row is None:
                st.tell(t, [FAILED_LOSS] * len(objectives) if objectives else FAILED_LOSS)
                continue
            value, measured, held_out = goal.score(row)
            t.set_user_attr("measured", measured)
            t.set_user_attr("held_out", held_out)  # kept unread until the fit has ended
            st.tell(t, goal.losses(measured) if objectives else value)
        if progress is not None:
            progress(_finished(st), total)
    result = _summarise(st, goal, free, base, workers, scheduler, seed, check_seeds, progress, total, objectives)
    result.robots = list(drawn)
    return result


def _finished(study) -> int:
    import optuna

    return sum(t.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL) for t in study.trials)


def _loss(trial):
    """A finished trial's total loss (the sum of its objectives), None if it has none."""
    return None if trial.values is None else sum(trial.values)


def _summarise(st, goal, free, base, workers, scheduler, seed, check_seeds, progress, total, objectives) -> Fit:
    """The Fit of a finished study: its best, the datasheet's loss, the spread, the held-out check."""
    done = [t for t in st.trials if _loss(t) is not None and max(t.values) < FAILED_LOSS]
    if not done:
        raise CalibrationError("no profile could be measured (every trial failed): see the sweep's errors")
    front = st.best_trials if objectives else []
    best = min(front or done, key=_loss)
    factors = {**base, **best.params}
    near = [t for t in done if _loss(t) <= _loss(best) + SPREAD_LOSS]
    spread = {k: [min(t.params[k] for t in near), max(t.params[k] for t in near)] for k in free}
    identified = [k for k in free if len(near) >= MIN_NEAR and spread[k][1] - spread[k][0] <= 2 * IDENTIFIED * factors[k]]
    first = _loss(st.trials[0]) if st.trials else None
    measured = dict(best.user_attrs.get("measured", {}))
    result = Fit(goal.to, goal.source, free, factors, _loss(best), first, measured,
                 kind=goal.kind, rows={k: goal.row(k, v) for k, v in measured.items()}, spread=spread,
                 identified=identified,
                 pareto=[{"number": t.number, "factors": {**base, **t.params}, "loss": _loss(t),
                          "objectives": dict(zip(objectives, t.values))} for t in front],
                 trials=[{"number": t.number, "factors": {**base, **t.params}, "loss": _loss(t),
                          "measured": t.user_attrs.get("measured", {})} for t in done])
    if isinstance(goal, TargetGoals) and check_seeds:
        result.check = check(factors, goal, range(seed, seed + check_seeds), workers, scheduler)
    elif not isinstance(goal, TargetGoals):  # a recording: the best replay's second half of flips
        result.check = {k: {"values": [v], "mean": v, **goal.row(k, v)}
                        for k, v in best.user_attrs.get("held_out", {}).items() if k in goal.to}
    if progress is not None:
        progress(total + check_seeds, total + check_seeds)
    return result


def check(factors: dict, goal: TargetGoals, seeds, workers=2, scheduler=None) -> dict:
    """Every target measured on the profile `factors` over drawn robots of `seeds`: {target: {"values",
    "mean", "goal", "residual" (of the mean), "met", "role"}}; an outcome's mean is its success rate."""
    seeds = tuple(seeds)
    points = goal.points([factors], seeds[0], role="all", seeds=seeds, spread=True)
    rows = _measure(points, workers, scheduler)
    out = {}
    for t in TARGETS:
        values = [rows[p.key][t.name] for p in points if p.key in rows and rows[p.key]["status"] == "ok"]
        values = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
        mean = sum(values) / len(values) if values else None
        out[t.name] = {"values": values, "mean": mean, **goal.row(t.name, mean)}
        if t.name not in goal.to:
            out[t.name].update(goal=t.paper, residual=t.residual(mean), met=t.met(mean))
        if t.outcome and mean is not None:  # met as the issue counts a claim: 4 of 5 the paper's way
            out[t.name]["met"] = holds(sum(v == out[t.name]["goal"] for v in values), len(values))
    return out
