"""What a fit matches: the paper's targets or measured ones (TargetGoals), or a recording (RecordingGoals).

Each goal says which sweep points measure a profile, how a measured row scores (the loss and the values it
counted), what is held out, and how each figure stands against its goal: the fit (calibration.fit) reads
nothing else about it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from flipwalker.experiments import replay
from flipwalker.experiments.targets import FIT, TARGET, TARGETS, loss


class CalibrationError(ValueError):
    """Goals or a study that cannot be used, in one sentence."""


def _points(experiment: str, design, profiles: list, extra: dict, seeds):
    from flipwalker.sweeps.points import Sweep

    out = []
    for factors in profiles:
        params = {**{k: [v] for k, v in factors.items()}, **{k: [v] for k, v in extra.items()}}
        out += Sweep(experiment, design, params, tuple(seeds)).points()
    return out


def declared(names, to: dict) -> tuple:
    """A fit's declared targets `names` (calibrate --fit), in TARGETS' order; CalibrationError where one is
    unknown, an outcome (a rate over drawn robots is checked, not fitted), or has no goal in `to`."""
    unknown = [n for n in names if n not in TARGET]
    if unknown:
        raise CalibrationError(f"--fit: unknown target {', '.join(unknown)}; known: "
                               + ", ".join(t.name for t in TARGETS if not t.outcome))
    outcomes = [n for n in names if TARGET[n].outcome]
    if outcomes:
        raise CalibrationError(f"--fit: {', '.join(outcomes)}: an outcome is checked over drawn robots, not fitted")
    missing = [n for n in names if n not in to]
    if missing:
        raise CalibrationError(f"--fit: no goal for {', '.join(missing)} in --to")
    return tuple(t.name for t in TARGETS if t.name in names)


class _Goals:
    """What both kinds share: the groups of a multi-objective fit (GROUPS: each a set of figures that pull
    together) and their losses."""

    GROUPS: dict = {}
    declared = None  # the fit's own targets where it declares them (TargetGoals), else None

    def groups(self) -> dict:
        """{objective: its figures among the goals}, the empty ones left out."""
        fitted = set(self.fitted())
        found = {g: [n for n in names if n in fitted] for g, names in self.GROUPS.items()}
        return {g: names for g, names in found.items() if names}

    def losses(self, measured: dict) -> list:
        """The loss of each group, by the one loss's own formula over its figures (their sum is that loss)."""
        return [self._loss_of(measured, names) for names in self.groups().values()]


class TargetGoals(_Goals):
    """The paper's targets (experiments.targets), or measured values of them: each profile is measured by
    the paper_targets experiment; the held-out targets over drawn robots after the fit (fit.check). `fit`: the
    targets that steer it, declared before it (default: experiments.targets.FIT, those of role "fit")."""

    kind = "targets"
    GROUPS = {"climb": ("climb_l_m", "climb_s_m", "climb_l_ledge_m", "climb_s_ledge_m"),
              "speed": ("drive_l_bl_s", "drive_s_bl_s", "flip_l_bl_s"),
              "energy": ("cot_flip", "cot_flip_fig5", "cot_drive")}  # what conflicts: a slow servo helps the
    # climb, not the speeds

    def __init__(self, to: dict, source: str, fit: tuple | None = None):
        self.to, self.source = to, source
        self.declared = declared(fit, to) if fit else None  # None: the targets' own roles
        self.fit = self.declared or FIT

    def points(self, profiles: list, seed: int, role: str | None = None, seeds=None, spread: bool = False):
        """The sweep points measuring `profiles`: the fit's targets (role None), or those `role` names."""
        from flipwalker.design.params import MODEL_L

        role = role or ("+".join(self.declared) if self.declared else "fit")
        return _points("paper_targets", MODEL_L, profiles, {"role": role, "spread": int(spread)},
                       (seed,) if seeds is None else seeds)

    def score(self, row: dict) -> tuple:
        """(loss, {target: value} it counted, {} held out) of a measured paper_targets row."""
        measured = {k: row[k] for k in self.fitted()}
        return loss(measured, self.to, self.fit), measured, {}

    def _loss_of(self, measured: dict, names) -> float:
        """experiments.targets.loss over the targets `names` of a measured {target: value}."""
        return loss(measured, {n: self.to[n] for n in names}, self.fit)

    def fitted(self) -> list:
        """The names the loss counts, in order."""
        return [t.name for t in TARGETS if t.name in self.fit and t.name in self.to]

    def label(self, name: str) -> str:
        t = TARGET[name]
        return t.label + (f" ({t.unit})" if t.unit and not t.outcome else "")

    def shown(self, name: str, value) -> str:
        t = TARGET[name]
        if value is None:
            return "—"
        return f"{value:.2f}" if t.outcome else f"{value * t.factor:.4g}"

    def row(self, name: str, value) -> dict:
        t, goal = TARGET[name], self.to.get(name)
        return {"goal": goal, "measured": value, "residual": t.residual(value, goal), "tolerance": t.tolerance,
                "role": "fit" if name in self.fit else "held-out", "met": t.met(value, goal)}


class RecordingGoals(_Goals):
    """A recording's features (experiments.replay): each profile replays its commands (the replay
    experiment); the held-out half of its flips is compared on the best profile after the fit."""

    kind = "recording"
    GROUPS = {"motion": ("fit_flip_s", "fit_flip_peak_rad_s", "fit_flip_trace"),
              "current": ("fit_flip_amps", "fit_drive_amps")}  # the IMUs' figures, and the cell's

    def __init__(self, path: str):
        from flipwalker.design.params import PRESETS

        self.path = str(Path(path).resolve())
        self.trace = replay.from_mcap(self.path)
        self.design = PRESETS[self.trace.model]
        found = replay.features(self.trace)
        self.to = {f"{part}_{k}": v for part, values in found.items() for k, v in values.items() if v is not None}
        if not any(k.startswith("fit_") and k != "fit_flip_trace" for k in self.to):
            raise CalibrationError(f"--to {path}: no flip ended done and no drive ran in the recording's first "
                                   "half: nothing to fit")
        self.source = f"the recording {path} (Model {self.trace.model}, {self.trace.terrain}, "\
                      f"{sum(c[2]['cmd'] == 'step' for c in self.trace.commands)} flips)"

    def points(self, profiles: list, seed: int):
        return _points("replay", self.design, profiles, {"recording": self.path}, (self.trace.seed,))

    def _part(self, row: dict, part: str) -> tuple:
        goals = {k[len(part) + 1:]: v for k, v in self.to.items() if k.startswith(part + "_")}
        values = {k: row.get(f"{part}_{k}") for k in goals}
        values = {k: None if v is None or (isinstance(v, float) and math.isnan(v)) else v for k, v in values.items()}
        return replay.loss(values, goals), {f"{part}_{k}": v for k, v in values.items()}

    def score(self, row: dict) -> tuple:
        """(loss over the fit half, its values, the held-out half's values) of a replay row."""
        fit_loss, measured = self._part(row, "fit")
        return fit_loss, measured, self._part(row, "held_out")[1]

    def _loss_of(self, measured: dict, names) -> float:
        """experiments.replay.loss over the figures `names` of a measured {figure: value}."""
        features = {self._split(n)[1]: n for n in names}
        return replay.loss({f: measured.get(n) for f, n in features.items()}, {f: self.to[n] for f, n in features.items()})

    def fitted(self) -> list:
        return [k for k in self.to if k.startswith("fit_")]

    @staticmethod
    def _split(name: str) -> tuple:
        """(part, feature) of a figure's name: ("held_out", "flip_s") of "held_out_flip_s"."""
        return ("held_out", name[9:]) if name.startswith("held_out_") else ("fit", name[4:])

    def label(self, name: str) -> str:
        part, feature = self._split(name)
        label, unit, _ = replay.FEATURES[feature]
        return f"{label}{' (' + unit + ')' if unit else ''}, {part.replace('_', ' ')} half"

    def shown(self, name: str, value) -> str:
        return "—" if value is None else f"{value:.4g}"

    def row(self, name: str, value) -> dict:
        part, feature = self._split(name)
        goal, tolerance = self.to.get(name), replay.FEATURES[feature][2]
        r = None if goal is None else replay.residual(feature, value, goal)
        return {"goal": goal, "measured": value, "residual": r, "tolerance": tolerance, "role": part.replace("_", "-"),
                "met": r is not None and abs(r) <= tolerance}


def goals(to: str, fit: tuple | None = None):
    """The goals `to` names: "paper" (the paper's measurements, experiments.targets); an MCAP recording
    (FILE.mcap: a robot's, `serve --robot URL --log`, or a twin's, `run --log`); or a JSON file of
    measurements: {"targets": {name: SI value}} (the robot's), or what `flipwalker run paper_targets --json`
    prints (a twin's: the mean of its runs' measured targets). `fit`: the targets that steer the fit (TargetGoals;
    default their own roles)."""
    if to == "paper":
        return TargetGoals({t.name: t.paper for t in TARGETS}, "the paper's measurements (experiments.targets)", fit)
    if fit and to.endswith(".mcap"):
        raise CalibrationError("--fit: only with --to paper or a JSON of targets (a recording fits the first half of "
                               "its flips and holds out the rest)")
    if to.endswith(".mcap"):
        if not Path(to).is_file():
            raise CalibrationError(f"--to {to}: no such file")
        try:
            return RecordingGoals(to)
        except replay.RecordingError as e:
            raise CalibrationError(f"--to {e}") from None
    try:
        data = json.loads(Path(to).read_text())
    except FileNotFoundError:
        raise CalibrationError(f"--to {to}: no such file (give paper, FILE.mcap, or a JSON of measured targets)") \
            from None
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
    if not fit and not any(TARGET[k].role == "fit" for k in found):
        raise CalibrationError(f"--to {to}: names no fit target ({', '.join(FIT)}; or declare them: --fit)")
    return TargetGoals({k: float(v) for k, v in found.items()}, to, fit)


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
