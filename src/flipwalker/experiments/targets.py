"""The paper's measurements as one experiment: every figure a calibration fits or holds out (TARGETS),
measured in the twin on the robot a calibration profile describes (sim.profile), so `flipwalker calibrate`
runs it on any sweep engine and `flipwalker sweep paper_targets` sweeps it like any other.

A target is a number the paper measured on its prototype (a climb, a speed, a cost of transport) or an
outcome it reports (the gap crossed, the stage one robot fails and two climb): outcomes count 1 or 0. Each
has the tolerance issue 19 asks of a calibrated twin and a role: "fit" targets steer the fit, "held-out"
ones are declared before it and only checked after. The timed figures are the paper's teleoperated runs
(experiments.operator: Fig. 5's wait between flips); the robot's own are `run flat`'s.
"""

from __future__ import annotations

from dataclasses import dataclass

from flipwalker import paper, protocol
from flipwalker.design import transport
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.experiments.harness import Conditions, conditions, under

CLIMB_SCAN, CLIMB_RESOLUTION = 0.01, 0.004  # m: the ledge search's grid and bisection, coarse enough for a fit
BETWEEN = MODEL_L.with_(name="L with a leg between S's and L's",  # 158.5 mm: Fig. 3(b)'s h between its two dots
                        leg_length=(MODEL_S.leg_length + MODEL_L.leg_length) / 2)


@dataclass(frozen=True)
class Target:
    """One measurement of the paper: `paper` (SI; 1 or 0 for an outcome), shown in `unit` (x factor), met
    within `tolerance` (relative; for an outcome, met when equal), steering the fit or held out of it."""

    name: str
    label: str
    paper: float
    unit: str
    factor: float
    tolerance: float
    role: str  # "fit" or "held-out"
    source: str

    @property
    def outcome(self) -> bool:
        return self.unit == "outcome"

    def residual(self, measured, goal: float | None = None) -> float | None:
        """measured - goal (default: the paper's), relative to the goal (an outcome: the plain difference);
        None if unmeasured."""
        goal = self.paper if goal is None else goal
        if measured is None:
            return None
        return measured - goal if self.outcome else measured / goal - 1.0

    def met(self, measured, goal: float | None = None) -> bool:
        r = self.residual(measured, goal)
        return r is not None and bool(r == 0 if self.outcome else abs(r) <= self.tolerance)  # JSON's bool


def _t1(key: str, figure: str):
    return paper.TABLE_1[key][figure].si


LEDGE = ("Table 1, h_trial read as the ledge's height, as the paper gives its stage's and frame's \"climbing "
         "height\" (docs/calibration.md)")
TARGETS = (
    Target("climb_l_m", "ledge climb, Model L", _t1("L", "h_trial"), "mm", 1e3, 0.15, "fit", "Table 1, h_trial"),
    Target("climb_s_m", "ledge climb, Model S", _t1("S", "h_trial"), "mm", 1e3, 0.15, "held-out", "Table 1, h_trial"),
    Target("climb_l_ledge_m", "ledge climb as the ledge's height, Model L", _t1("L", "h_trial"), "mm", 1e3, 0.15,
           "held-out", LEDGE),
    Target("climb_s_ledge_m", "ledge climb as the ledge's height, Model S", _t1("S", "h_trial"), "mm", 1e3, 0.15,
           "held-out", LEDGE),
    Target("drive_l_bl_s", "driving speed, Model L", _t1("L", "drive_speed"), "BL/s", 1.0, 0.10, "fit", "Table 1"),
    Target("drive_s_bl_s", "driving speed, Model S", _t1("S", "drive_speed"), "BL/s", 1.0, 0.10, "fit", "Table 1"),
    Target("flip_l_bl_s", "flip-walking speed with the operator, Model L", _t1("L", "flip_speed"), "BL/s", 1.0,
           0.15, "fit", "Table 1, maximum flipping speed (teleoperated)"),
    Target("cot_flip", "cost of transport flipping, with the operator", transport.PAPER_COT["flipping"], "", 1.0,
           0.20, "fit", "Section IV-C, eq. (17), 2.5 m"),
    Target("cot_flip_fig5", "cost of transport flipping, the operator at Fig. 5's pace (2 s between flips)",
           transport.PAPER_COT["flipping"], "", 1.0, 0.20, "held-out",
           "Section IV-C gives no pace for its CoT run; Fig. 5 times the paper's operator (docs/calibration.md)"),
    Target("cot_drive", "cost of transport driving", transport.PAPER_COT["driving"], "", 1.0, 0.20, "fit",
           "Section IV-C, eq. (17), 2.5 m"),
    Target("gap_crossed", "the 180 mm gap crossed, Model L", 1.0, "outcome", 1.0, 0.0, "held-out", "Fig. 5"),
    Target("stage_alone", "one Model L alone climbs the 80 mm stage", 0.0, "outcome", 1.0, 0.0, "held-out",
           "Section IV-B: \"what a single FlipWalker alone cannot achieve\""),
    Target("stage_two", "two Model L climb the 80 mm stage", 1.0, "outcome", 1.0, 0.0, "held-out", "Fig. 7"),
    Target("frame_two", "two Model L climb the 138.7 mm frame", 1.0, "outcome", 1.0, 0.0, "held-out", "Fig. 8"),
    Target("climb_between", "a leg between S's and L's (158.5 mm, on L) climbs between them", 1.0, "outcome", 1.0,
           0.0, "held-out", "Fig. 3(b): h grows with L (eq. (3)); issue 19"),
)
TARGET = {t.name: t for t in TARGETS}
ROLES = ("fit", "held-out", "all")
FIT = tuple(t.name for t in TARGETS if t.role == "fit")  # what a fit steers by, unless it declares its own


def role_error(role) -> str | None:
    """Why `role` names no targets (see wanted), or None."""
    if role in ROLES:
        return None
    names = role.split("+") if isinstance(role, str) else []
    unknown = [n for n in names if n not in TARGET]
    if names and not unknown:
        return None
    return f"allowed: {', '.join(ROLES)}, or target names joined by '+'" + (
        f" (unknown: {', '.join(map(repr, unknown))})" if names else "")


def wanted(role: str) -> tuple:
    """The targets `role` names: "fit", "held-out", "all", or target names joined by "+" (a fit's declared set:
    calibrate --fit); ValueError says what is wrong."""
    why = role_error(role)
    if why:
        raise ValueError(f"role {role!r}: {why}")
    return tuple(t.name for t in TARGETS if role in ("all", t.role)) if role in ROLES else tuple(role.split("+"))


def loss(measured: dict, to: dict | None = None, fit: tuple = FIT) -> float:
    """What a fit minimises: the sum over its targets `fit` (default: those of role "fit") that `to` holds
    (default: the paper's) of the squared residual in units of its tolerance; an unmeasured one counts 100 (a
    run that failed outright)."""
    total = 0.0
    for t in TARGETS:
        if t.name not in fit or (to is not None and t.name not in to):
            continue
        residual = t.residual(measured.get(t.name), None if to is None else to[t.name])
        total += 100.0 if residual is None else (residual / t.tolerance) ** 2
    return total


def _climbs(design, seed) -> tuple:
    """(h at the hinge, the ledge's height) of `design`'s highest climb, from one search (None, None where
    nothing climbed)."""
    from flipwalker.experiments.climb import measured_climbing_height

    found = measured_climbing_height(design, seed, CLIMB_SCAN, CLIMB_RESOLUTION)
    return found["climb_height_m"], found["ledge_m"]


def _climb(design, seed):
    return _climbs(design, seed)[0]


def leg_between(seed, known: dict) -> float | None:
    """1 where BETWEEN's climb lies between Model S's and Model L's (those in `known` reused), 0 where not,
    None where one of the three climbed nothing."""
    short = known["climb_s_m"] if "climb_s_m" in known else _climb(MODEL_S, seed)
    long = known["climb_l_m"] if "climb_l_m" in known else _climb(MODEL_L, seed)
    mid = _climb(BETWEEN, seed)
    return None if None in (short, mid, long) else float(short <= mid <= long)


def _timed(seed):
    """Model L's operated flip-walk and its drive over 2.5 m: (flip speed, flip CoT, drive speed, drive CoT);
    a run that did not end done gives None for its two."""
    from flipwalker.experiments.cot import cost_of_transport

    runs = cost_of_transport(MODEL_L, seed, modes=("operated", "drive"))
    out = []
    for mode in ("operated", "drive"):
        r = runs[mode]
        done = r["outcome"] == protocol.DONE
        out += [r["twin_speed_bl_per_s"] if done else None, r["twin_cot"] if done else None]
    return out


def _at_fig5(seed, known: dict) -> float | None:
    """Model L's flip-walk CoT over 2.5 m with the operator at Fig. 5's pace (experiments.operator.PAUSE_S):
    the operated run's (in `known`) where that is already its wait; None if it did not end done."""
    from flipwalker.experiments.cot import cost_of_transport
    from flipwalker.experiments.operator import PAUSE_S

    if conditions().operator_s == PAUSE_S and "cot_flip" in known:
        return known["cot_flip"]
    r = cost_of_transport(MODEL_L, seed, modes=("fig5",))["fig5"]
    return r["twin_cot"] if r["outcome"] == protocol.DONE else None


def _drive_s(seed):
    from flipwalker.experiments.drive import run_drive

    r = run_drive(MODEL_S, transport.PAPER_DISTANCE, seed)
    return r.speed_bl_per_s if r.outcome == protocol.DONE else None


def _coop(kind, seed):
    from flipwalker.experiments.coop import run_coop

    r = run_coop(MODEL_L, kind, seed=seed)
    return float(r.success), float(r.single_robot_success)


def measure(seed: int = 0, role: str = "all") -> dict:
    """Every target `role` names (wanted: "fit", "held-out", "all" or names) measured in the twin as conditions()
    describe it (the profile, a drawn robot with spread; the operator is the paper's,
    experiments.operator.paper_pause, unless conditions set one): {name: value or None}."""
    from flipwalker.experiments.gap import run_gap
    from flipwalker.experiments.operator import paper_pause

    asked = set(wanted(role))
    now = conditions()
    out = {}
    with under(Conditions(now.spread, now.operator_s or paper_pause(now.profile), now.profile)):
        for design, key in ((MODEL_L, "climb_l"), (MODEL_S, "climb_s")):
            if asked & {key + "_m", key + "_ledge_m"}:
                out[key + "_m"], out[key + "_ledge_m"] = _climbs(design, seed)
        if "climb_between" in asked:
            out["climb_between"] = leg_between(seed, out)
        if asked & {"flip_l_bl_s", "cot_flip", "drive_l_bl_s", "cot_drive"}:
            out["flip_l_bl_s"], out["cot_flip"], out["drive_l_bl_s"], out["cot_drive"] = _timed(seed)
        if "cot_flip_fig5" in asked:
            out["cot_flip_fig5"] = _at_fig5(seed, out)
        if "drive_s_bl_s" in asked:
            out["drive_s_bl_s"] = _drive_s(seed)
        if "gap_crossed" in asked:
            out["gap_crossed"] = float(run_gap(MODEL_L, paper.GAP.si, seed).crossed)
        if asked & {"stage_two", "stage_alone"}:
            out["stage_two"], out["stage_alone"] = _coop("stage", seed)
        if "frame_two" in asked:
            out["frame_two"], _ = _coop("frame", seed)
    return {name: out[name] for name in TARGET if name in asked}
