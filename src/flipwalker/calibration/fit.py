"""The fit: Optuna proposes calibration profiles, the sweep engines measure the fit targets of each (the
registered experiment paper_targets, one point a profile), and the loss (experiments.targets.loss) scores it.

- The engine is Optuna's TPE (multivariate, a constant liar so a batch of `workers` proposals spreads out),
  asked a batch at a time: local processes or Dask measure the batch. The study can live in a journal file
  (`study`): a fit stopped part-way goes on from its last finished trial, and refuses other goals.
- Every factor stays inside its range (sim.profile.FACTORS); factors not freed stay at `fixed` (or 1).
- The first trial is the datasheet twin, so the fit reports how far it moved from it.
- Honest fitting: the held-out targets (experiments.targets, role "held-out") are declared before the fit
  and only measured after it, on the best profile, over `check_seeds` drawn robots; their errors stand
  apart. `spread` is each factor's range among the fits within SPREAD_LOSS of the best: what the
  measurements cannot pin down.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from flipwalker.experiments.targets import TARGET, TARGETS, loss
from flipwalker.sim.profile import DATASHEET, FACTORS

FAILED_LOSS = 1e4  # a profile whose point did not run (diverged, invalid): the worst score, not a crash
SPREAD_LOSS = 1.0  # a fit within this much loss of the best is as good as the data can tell


class CalibrationError(ValueError):
    """Goals or a study that cannot be used, in one sentence."""


def goals(to: str) -> tuple[dict, str]:
    """({target: goal SI}, where from) for `to`: "paper" (the paper's measurements, experiments.targets), or a
    JSON file of measurements: {"targets": {name: SI value}} (the robot's), or what `flipwalker run
    paper_targets --json` prints (a twin's: the mean of its runs' measured targets)."""
    import json
    from pathlib import Path

    if to == "paper":
        return {t.name: t.paper for t in TARGETS}, "the paper's measurements (experiments.targets)"
    try:
        data = json.loads(Path(to).read_text())
    except FileNotFoundError:
        raise CalibrationError(f"--to {to}: no such file (give paper, or a JSON of measured targets)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise CalibrationError(f"--to {to}: not JSON ({e})") from None
    found = (data.get("targets") or _mean_of(data.get("runs"))) if isinstance(data, dict) else None
    if not isinstance(found, dict) or not found:
        raise CalibrationError(f"--to {to}: no \"targets\" object (nor the runs of `run paper_targets --json`)")
    unknown = sorted(set(found) - set(TARGET))
    if unknown:
        raise CalibrationError(f"--to {to}: unknown target {', '.join(unknown)}; known: {', '.join(TARGET)}")
    bad = [k for k, v in found.items() if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0)
           and not TARGET[k].outcome]
    if bad:
        raise CalibrationError(f"--to {to}: {', '.join(bad)} must be positive numbers")
    if not any(TARGET[k].role == "fit" for k in found):
        raise CalibrationError(f"--to {to}: names no fit target ({', '.join(t.name for t in TARGETS if t.role == 'fit')})")
    return {k: float(v) for k, v in found.items()}, to


def _mean_of(runs) -> dict | None:
    """The mean of each target the runs of `run paper_targets --json` measured (None: not such runs)."""
    if not isinstance(runs, list) or not all(isinstance(r, dict) for r in runs):
        return None
    out = {}
    for name in TARGET:
        values = [r[name] for r in runs if isinstance(r.get(name), (int, float))]
        if values:
            out[name] = sum(values) / len(values)
    return out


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
    check: dict = field(default_factory=dict)  # target -> {"values", "mean", "goal", "residual", "met"}
    spread: dict = field(default_factory=dict)  # factor -> [low, high]
    trials: list = field(default_factory=list)  # {"number", "factors", "loss", "measured"}

    def profile(self, name: str, versions: dict) -> dict:
        """The profile JSON `run --calibration FILE` reads ("factors") with everything the fit found."""
        return {"name": name, "fitted_to": self.source, "factors": self.factors, "free": self.free,
                "loss": self.loss, "datasheet_loss": self.datasheet_loss,
                "targets": {k: _row(k, self.to.get(k), v) for k, v in self.measured.items()},
                "check": self.check, "spread": self.spread, "trials": len(self.trials), "versions": versions}

    def as_dict(self) -> dict:
        return asdict(self)


def _row(name: str, goal, value) -> dict:
    """How `value` stands against `goal` for target `name`, as the profile JSON carries it."""
    t = TARGET[name]
    return {"goal": goal, "measured": value, "residual": t.residual(value, goal), "tolerance": t.tolerance,
            "role": t.role, "met": t.met(value, goal)}


def _points(profiles: list, role: str, seeds, spread: bool):
    """One paper_targets point per (profile, seed)."""
    from flipwalker.design.params import MODEL_L
    from flipwalker.sweeps.points import Sweep

    out = []
    for factors in profiles:
        params = {**{k: [v] for k, v in factors.items()}, "role": [role], "spread": [int(spread)]}
        out += Sweep("paper_targets", MODEL_L, params, tuple(seeds)).points()
    return out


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


def _study(path, seed: int, to: dict, free: list):
    """The Optuna study, from the journal at `path` if there is one (its goals must be these)."""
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
                                direction="minimize", load_if_exists=True)
    asked = {"to": to, "free": free}
    if "asked" in study.user_attrs and study.user_attrs["asked"] != asked:
        raise CalibrationError(f"the study in {path} fitted other goals or factors: give another --study, or "
                               "delete it to start over")
    study.set_user_attr("asked", asked)
    return study


def fit(to: dict, source: str = "paper", free=None, fixed: dict | None = None, trials: int = 60, workers: int = 2,
        scheduler: str | None = None, study=None, seed: int = 0, check_seeds: int = 5, progress=None) -> Fit:
    """Fit the factors named in `free` (default: all) to the goals `to`; progress(done, total) after each
    trial, then after each held-out seed (done past total). The rest stay at `fixed` (default 1)."""
    import optuna

    free = [f.name for f in FACTORS] if free is None else list(free)
    unknown = sorted(set(free) - set(DATASHEET))
    if unknown or not free:
        raise CalibrationError(f"factors {', '.join(unknown) or '(none)'}: choose from {', '.join(DATASHEET)}")
    base = {**DATASHEET, **(fixed or {})}
    ranges = {f.name: optuna.distributions.FloatDistribution(f.low, f.high) for f in FACTORS if f.name in free}
    st = _study(study, seed, to, free)
    if not st.trials:
        st.enqueue_trial({k: base[k] for k in free})  # the datasheet twin (or the fixed base) first
    total = max(trials, len(st.trials))
    while _finished(st) < trials:
        batch = [st.ask(ranges) for _ in range(min(workers, trials - _finished(st)))]
        profiles = [{**base, **t.params} for t in batch]
        points = _points(profiles, "fit", (seed,), False)
        rows = _measure(points, workers, scheduler)
        for t, p in zip(batch, points):
            row = rows.get(p.key)
            if row is None or row["status"] != "ok":
                st.tell(t, FAILED_LOSS)
                continue
            measured = {k: row[k] for k in TARGET if TARGET[k].role == "fit" and k in to}
            t.set_user_attr("measured", measured)
            st.tell(t, loss(measured, to))
        if progress is not None:
            progress(_finished(st), total)
    return _summarise(st, to, source, free, base, workers, scheduler, seed, check_seeds, progress, total)


def _finished(study) -> int:
    import optuna

    return sum(t.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL) for t in study.trials)


def _summarise(st, to, source, free, base, workers, scheduler, seed, check_seeds, progress, total) -> Fit:
    """The Fit of a finished study: its best, the datasheet's loss, the spread, the held-out check."""
    done = [t for t in st.trials if t.value is not None]
    best = min(done, key=lambda t: t.value)
    factors = {**base, **best.params}
    near = [t for t in done if t.value <= best.value + SPREAD_LOSS]
    spread = {k: [min(t.params[k] for t in near), max(t.params[k] for t in near)] for k in free}
    first = st.trials[0] if st.trials and st.trials[0].value is not None else None
    result = Fit(to, source, free, factors, best.value, None if first is None else first.value,
                 dict(best.user_attrs.get("measured", {})), spread=spread,
                 trials=[{"number": t.number, "factors": {**base, **t.params}, "loss": t.value,
                          "measured": t.user_attrs.get("measured", {})} for t in done])
    if check_seeds:
        result.check = check(factors, to, range(seed, seed + check_seeds), workers, scheduler)
        if progress is not None:
            progress(total + check_seeds, total + check_seeds)
    return result


def check(factors: dict, to: dict, seeds, workers=2, scheduler=None) -> dict:
    """Every target measured on the profile `factors` over drawn robots of `seeds`: {target: {"values",
    "mean", "goal", "residual" (of the mean), "met", "role"}}; an outcome's mean is its success rate."""
    points = _points([factors], "all", seeds, True)
    rows = _measure(points, workers, scheduler)
    out = {}
    for t in TARGETS:
        values = [rows[p.key][t.name] for p in points if p.key in rows and rows[p.key]["status"] == "ok"]
        values = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
        mean = sum(values) / len(values) if values else None
        goal = to.get(t.name, t.paper)
        out[t.name] = {"values": values, "mean": mean, **_row(t.name, goal, mean)}
        if t.outcome and mean is not None:  # met as the issue counts a claim: 4 of 5 the paper's way
            out[t.name]["met"] = sum(v == goal for v in values) >= math.ceil(0.8 * len(values) - 1e-9)
    return out
