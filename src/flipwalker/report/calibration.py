"""Issue 19's three columns: every target of experiments.targets as the paper measured it, on the datasheet
twin and on a calibrated one (`flipwalker report --calibration NAME|FILE`), each twin's residual and whether
it meets the target's tolerance; under the table, what the fit cannot match and why.

The measurements are report jobs (report.jobs, so they share --workers with the report's runs): one
experiments.targets.measure per twin and robot, as the registered experiment paper_targets runs it, on the
mean robot of the report's seed and, with `drawn`, on that many drawn robots (sim.trials) too. `section`
builds the rows from the measurements alone (SI in; out in the edge's units: mm, BL/s, outcomes yes/no),
`lines` renders them as Markdown, `html` as the page's table. The reasons come from the profile's JSON where
it states them ("reasons": {target: text}), else from a fixed line per kind of target that points to
docs/calibration.md.
"""

from __future__ import annotations

import re
from html import escape

from flipwalker.experiments.harness import holds, needed, of
from flipwalker.experiments.targets import FIT, TARGET, TARGETS, loss
from flipwalker.report.markdown import fmt

TITLE = "Calibration: paper | datasheet twin | calibrated twin"
WHY_TITLE = "What the fit cannot match, and why"
TWINS = ("datasheet", "calibrated")
NUMERIC = {3, 5, 6, 7, 8}  # the table's columns aligned right
STOPS, MECHANISMS = "What the fit matches, and what it cannot", "Mechanisms"
PACE = "Readings of the CoT run's pace"
LEDGE = "The obstacles' \"climbing height\": one word for h_trial, the stage and the frame"
KIND = {"climb_l_m": "climb", "climb_s_m": "climb", "climb_between": "climb", "drive_l_bl_s": "drive",
        "climb_l_ledge_m": "ledge", "climb_s_ledge_m": "ledge",
        "drive_s_bl_s": "drive", "cot_flip_fig5": "cot_pace",
        "cot_drive": "drive", "cot_flip": "cot_flip", "flip_l_bl_s": "operated", "gap_crossed": "gap",
        "stage_alone": "alone", "stage_two": "two", "frame_two": "two"}
WHY = {  # what docs/calibration.md says of each kind of target (written of the shipped `paper` fit)
    "climb": (STOPS, "the legs' sweep (`leg_rate`, the paper's firmware as read from Fig. 5's 1-2 s flips), fitted "
              "over drawn robots (`--fit-robots`), brings Model L within 10 % over ten others; a swept climb "
              "either coasts over or props short, by the frictions, so the robots spread 81-96 mm; Model S stays "
              "about 40 % above: no reading of h_trial meets both, and a rolling sphere does not reproduce the "
              "paper's explanation (its small leg tip); a tip's grip falling with its radius "
              "(`tip_friction_exponent`, fitted with S's climb declared a fit target) takes 8 mm from S's drawn "
              "robots, 17 mm at a converged 1 ms step (`paper-1ms`); at a fixed sweep a shorter leg turns the segment faster at the cut-off and coasts over from higher "
              "ledges, so a leg between climbs above L's"),
    "drive": (STOPS, "slower wheel motors bring the speeds near the paper's but spend longer at the drive; the TT "
              "motors' current per torque (`wheel_stall_current`: a stall current of 0.6-2.8 A across datasheets, "
              "fitted on the rest held to 0.98 A against the twin's 1.5) brings the energy in: +3 % on the mean "
              "robot, +8 % over ten drawn robots, some of them faster and cheaper with unequal motors"),
    "cot_flip": (STOPS, "with the legs swept and the operator's fitted wait the robot walks at the paper's speed, "
                 "so the idle energy matches; with a level winding current its servos drew about 111 J over 2.5 m "
                 "against the paper's about 195 J; a hobby servo pulses its motor at a few hundred hertz, and the "
                 "rail supplies the pulses' height (`servo_pwm_ratio`, fitted on the rest held): 165 J, the "
                 "walk's speed unchanged, the CoT within 10 %; the ratio itself is not pinned (3.4-57 among the "
                 "best fits)"),
    "cot_pace": (PACE, "the paper gives no pace for its CoT run; at Fig. 5's 2 s between flips the idle energy "
                 "grows with the run's time while the servos' stays, so this CoT follows the operator's wait, "
                 "which the twin takes from Fig. 5 and does not fit"),
    "ledge": (LEDGE, "the twin's h is the paper's, B at the hinge, 16 mm above the ledge's top; read as the "
              "ledge's height, as the paper gives its stage's and frame's, both climbs lie 16 mm lower: over ten "
              "drawn robots Model L -11 % and Model S +3 % (+22 % without the tip's friction falling with its "
              "radius, `tip_friction_exponent`, fitted on S's climb at the hinge: the same runs read 16 mm lower, "
              "not an independent check); the mean robot climbs lower than the drawn ones"),
    "operated": (MECHANISMS, "the operated speed follows the legs' sweep and the operator's wait between flips "
                 "(`operator_pause_s`, fitted in 0-2.5 s against Fig. 5's 2 s)"),
    "gap": (STOPS, "a slowly swept push from the bridge needs its tips further from the near edge; cross_gap backs "
            "further and tries again, and a robot whose try falls over onto its edge is lost"),
    "alone": (STOPS, "a robot with fast or strong enough servos climbs the 80 mm stage alone (on the shipped "
              "`paper` none of ten drawn robots; on the previous fit two did: the fastest segment-b servo and the "
              "strongest servos)"),
    "two": (STOPS, "with the legs swept the climber rises slowly from the assistant, on the frame from its stacked "
            "top, 67 mm in the twin against Table 1's 100 mm (the stacked height is not modelled: "
            "docs/paper-errata.md E8), so it has 72 mm to climb there where the paper's had 39 mm"),
}


def jobs(spec: str | None, seed: int = 0, drawn: int = 0) -> dict:
    """The report jobs (report.jobs.run_jobs) that measure every target on the datasheet twin and on the
    profile `spec` names, the mean robot of `seed` and `drawn` drawn robots (seeds seed..seed+drawn-1) of
    each; none where spec is None."""
    if spec is None:
        return {}
    from flipwalker.sim.profile import load

    out = {}
    for twin, factors in (("calibrated", load(spec)), ("datasheet", None)):
        out[f"calibration {twin}"] = (measured, factors, seed, False, f"{twin} twin: the paper's targets")
        for s in range(seed, seed + drawn):
            out[f"calibration {twin} drawn {s}"] = (measured, factors, s, True,
                                                    f"{twin} twin: the paper's targets, drawn robot {s}")
    return out


def measured(factors: dict | None, seed: int, spread: bool, label: str, progress=None) -> dict:
    """Every target (SI; None: unmeasured) on the profile `factors` (None: the datasheet twin), the mean
    robot of `seed` or, with `spread`, the one it draws."""
    from flipwalker.experiments.harness import Conditions, under
    from flipwalker.experiments.targets import measure

    if progress is not None:
        progress(label, 0, 1)
    with under(Conditions(spread=spread, profile=factors)):
        found = measure(seed, "all")
    if progress is not None:
        progress(label, 1, 1)
    return found


def data(spec: str | None, seed: int, drawn: int, done: dict, took: dict) -> dict:
    """{"calibration_columns": section} from the finished jobs (run_jobs' two dicts); {} where spec is None."""
    if spec is None:
        return {}
    means = {twin: done[f"calibration {twin}"] for twin in TWINS}
    robots = {twin: [done[f"calibration {twin} drawn {s}"] for s in range(seed, seed + drawn)] for twin in TWINS}
    seconds = sum(s for key, s in took.items() if key.startswith("calibration "))
    return {"calibration_columns": section(spec, means, robots, seed, reasons(spec), seconds, steered(spec))}


def _written(spec: str) -> dict:
    """The JSON of the profile `spec` names, as `flipwalker calibrate` wrote it ({} where there is none)."""
    import json
    from pathlib import Path

    from flipwalker.sim.profile import shipped

    try:
        found = json.loads((shipped().get(spec) or Path(spec)).read_text())
    except (OSError, ValueError):
        return {}
    return found if isinstance(found, dict) else {}


def reasons(spec: str) -> dict:
    """{target: why the fit cannot match it} as the profile's JSON states them ("reasons"); {} if it has none."""
    found = _written(spec).get("reasons")
    return {k: v for k, v in found.items() if k in TARGET and isinstance(v, str)} if isinstance(found, dict) else {}


def steered(spec: str) -> tuple:
    """The targets the profile's fit steered by, as its JSON's rows record their roles (a fit may declare its
    own: calibrate --fit); experiments.targets.FIT where it records none."""
    rows = _written(spec).get("targets")
    rows = rows if isinstance(rows, dict) else {}
    return tuple(t.name for t in TARGETS if isinstance(rows.get(t.name), dict) and rows[t.name].get("role") == "fit") \
        or FIT


def section(profile: str, means: dict, robots: dict | None = None, seed: int = 0, stated: dict | None = None,
            seconds: float | None = None, fit: tuple = FIT) -> dict:
    """The section's data: means {"datasheet": {target: SI}, "calibrated": {...}} on the mean robot of `seed`;
    robots {twin: [such a dict per drawn robot]} (None or empty lists: none drawn); stated: the profile's own
    reasons; seconds: the twin runs' wall time; fit: the targets its fit steered by (steered)."""
    robots = robots or {twin: [] for twin in TWINS}
    return {"title": TITLE, "profile": profile, "seed": seed, "drawn": len(robots["calibrated"]),
            "rows": [row(t, means, robots, "fit" if t.name in fit else "held-out") for t in TARGETS],
            "loss": {twin: loss(means[twin], fit=fit) for twin in TWINS}, "reasons": dict(stated or {}),
            "seconds": seconds}


def _edge(t, value):
    """An SI value of target t in the edge's unit: x factor, an outcome as True/False; None stays None."""
    if value is None:
        return None
    return bool(value) if t.outcome else value * t.factor


def row(t, means: dict, robots: dict, role: str) -> dict:
    """One target in `role`: the paper's value, each twin's value, residual and met (and its drawn robots')."""
    r = {"target": t.name, "label": t.label, "role": role, "unit": "yes/no" if t.outcome else t.unit or "-",
         "tolerance": t.tolerance, "source": t.source, "paper": _edge(t, t.paper)}
    for twin in TWINS:
        value = means[twin].get(t.name)
        r.update({twin: _edge(t, value), f"{twin}_residual": t.residual(value), f"{twin}_met": t.met(value)})
        if robots.get(twin):
            r[f"{twin}_drawn"] = drawn_robots(t, [m.get(t.name) for m in robots[twin]])
    return r


def drawn_robots(t, values: list) -> dict:
    """Target t over drawn robots (SI values, None unmeasured): a number's mean, range and residual, met as its
    mean is; an outcome's count, met where 8 of 10 (4 of 5) robots agree with the paper (experiments.harness.holds)."""
    got = [v for v in values if v is not None]
    if t.outcome:
        agree = sum(v == t.paper for v in got)
        return {"tries": len(values), "yes": sum(bool(v) for v in got), "agree": agree,
                "met": holds(agree, len(values))}
    mean = sum(got) / len(got) if got else None
    return {"tries": len(values), "measured": len(got), "values": [v * t.factor for v in got],
            "mean": _edge(t, mean), "low": _edge(t, min(got, default=None)), "high": _edge(t, max(got, default=None)),
            "residual": t.residual(mean), "met": t.met(mean)}


def _value(x) -> str:
    return "yes" if x is True else "no" if x is False else fmt(x)


def _residual(r, outcome: bool) -> str:
    if r is None:
        return "unmeasured"
    return ("same" if r == 0 else "differs") if outcome else f"{100 * r:+.0f} %"


def _drawn_cell(d: dict, outcome: bool) -> str:
    if outcome:
        return of(d["yes"], d["tries"], "yes")
    if d["mean"] is None:
        return f"unmeasured on {d['tries']}"
    some = "" if d["measured"] == d["tries"] else f", {d['measured']} of {d['tries']} measured"
    return f"{fmt(d['mean'])} ({fmt(d['low'])}-{fmt(d['high'])}), {_residual(d['residual'], False)}{some}"


def _yes(met: bool) -> str:
    return "yes" if met else "no"


def header(s: dict) -> list[str]:
    """The table's column names."""
    name, n = s["profile"], s["drawn"]
    out = ["target", "role", "unit", "paper", "tolerance", "datasheet twin", "residual", f"calibrated twin (`{name}`)",
           "residual", "met: datasheet → calibrated"]
    return out + ([f"datasheet twin, {n} drawn robots", f"`{name}`, {n} drawn robots",
                   "met drawn: datasheet → calibrated"] if n else [])


def cells(s: dict) -> list[list[str]]:
    """Each row's cells, as the Markdown and the page both show them."""
    out = []
    for r in s["rows"]:
        outcome = r["unit"] == "yes/no"
        tolerance = "equal" + (f" ({needed(s['drawn'])} of {s['drawn']} drawn)" if s["drawn"]
                               else "") if outcome else f"{100 * r['tolerance']:g} %"
        line = [r["label"], r["role"].replace("-", " "), r["unit"], _value(r["paper"]), tolerance,
                _value(r["datasheet"]), _residual(r["datasheet_residual"], outcome), _value(r["calibrated"]),
                _residual(r["calibrated_residual"], outcome),
                f"{_yes(r['datasheet_met'])} → {_yes(r['calibrated_met'])}"]
        if s["drawn"]:
            ds, cal = r["datasheet_drawn"], r["calibrated_drawn"]
            line += [_drawn_cell(ds, outcome), _drawn_cell(cal, outcome), f"{_yes(ds['met'])} → {_yes(cal['met'])}"]
        out.append(line)
    return out


def made(s: dict) -> str:
    """The line under the table: how the columns were measured, the two losses, the time."""
    n, seed = s["drawn"], s["seed"]
    robots = f", and {n} drawn robots of each (seeds {seed}-{seed + n - 1}, sim.trials)" if n else ""
    took = "" if s["seconds"] is None else (f"; its {2 * (1 + n)} measurements took {s['seconds']:.0f} s, summed "
                                            "over the report's processes")
    return (f"Every target of `experiments.targets` measured by `experiments.targets.measure` (the experiment "
            f"`paper_targets`) on the mean robot of seed {seed} of the datasheet twin and of `{s['profile']}`"
            f"{robots}; the climbs on the fit's coarse search; outcomes met when equal. Loss (the fit targets' "
            f"squared residuals in their tolerances, what `flipwalker calibrate` minimises): datasheet twin "
            f"{s['loss']['datasheet']:.1f}, `{s['profile']}` {s['loss']['calibrated']:.1f}{took}.")


def _moved(r: dict, outcome: bool) -> str:
    """How the profile moved a target from the datasheet twin's value."""
    ds, cal = r["datasheet_residual"], r["calibrated_residual"]
    if ds is None or cal is None:
        return ""
    if outcome:
        return ": the profile lost it" if r["datasheet_met"] else ": neither twin matches it"
    change = round(100 * (abs(ds) - abs(cal)))
    points = f"{abs(change)} point{'s' * (abs(change) != 1)}"
    return (f": {points} nearer the paper than the datasheet twin" if change > 0 else
            f": {points} further from the paper than the datasheet twin" if change < 0 else
            ": no nearer the paper than the datasheet twin")


def misses(s: dict) -> list[tuple[str, str]]:
    """(target's label, what the data say and why) for each target the calibrated twin does not meet, on the
    mean robot or over the drawn robots."""
    out = []
    for r in s["rows"]:
        drawn = r.get("calibrated_drawn")
        if r["calibrated_met"] and (drawn is None or drawn["met"]):
            continue
        outcome, unit = r["unit"] == "yes/no", "" if r["unit"] in ("yes/no", "-") else " " + r["unit"]
        what = "held out" if r["role"] == "held-out" else "fit"
        limit = "" if outcome else f", tolerance {100 * r['tolerance']:g} %"
        text = (f"({what}{limit}): the paper {_value(r['paper'])}{unit}; `{s['profile']}` {_value(r['calibrated'])}"
                f"{'' if outcome else ' (' + _residual(r['calibrated_residual'], False) + ')'}, the datasheet twin "
                f"{_value(r['datasheet'])}{'' if outcome else ' (' + _residual(r['datasheet_residual'], False) + ')'}"
                f"{_moved(r, outcome)}")
        if drawn is not None:
            text += (f"; over {s['drawn']} drawn robots {_drawn_cell(drawn, outcome)}"
                     + (" (met on the mean robot, not over the drawn robots)" if r["calibrated_met"] else ""))
        out.append((r["label"], f"{text}. Why: {why(r['target'], s['reasons'])}."))
    return out


def why(target: str, stated: dict) -> str:
    """The profile's own reason for `target`, else what docs/calibration.md says of its kind."""
    if target in stated:
        return f"{stated[target].rstrip('.')} (the profile's JSON)"
    heading, text = WHY[KIND[target]]
    return text if heading is None else f"{text} (docs/calibration.md, \"{heading}\", of the shipped `paper` fit)"


def met_line(s: dict) -> str:
    met = [r["label"] for r in s["rows"] if r["calibrated_met"] and r.get("calibrated_drawn", {"met": True})["met"]]
    return f"Met by `{s['profile']}`: " + ("; ".join(met) if met else "none") + "."


def lines(s: dict) -> list[str]:
    """The section as Markdown: the table, the line saying how it was made, then what the fit cannot match."""
    head = header(s)
    out = [f"## {s['title']}", "", "| " + " | ".join(head) + " |",
           "|" + "".join("---:|" if i in NUMERIC else "---|" for i in range(len(head)))]
    out += ["| " + " | ".join(c) + " |" for c in cells(s)]
    out += ["", made(s), "", f"### {WHY_TITLE}", ""]
    out += [f"- **{label}** {text}" for label, text in misses(s)] or ["- nothing: every target is met."]
    return out + ["", met_line(s), ""]


def _code(text: str) -> str:
    """Escaped text with its `code` spans as <code>."""
    return re.sub(r"`([^`]*)`", r"<code>\1</code>", escape(text))


def html(s: dict) -> list[str]:
    """The section as the page (report.html) shows it: the same cells, then what the fit cannot match."""
    out = [f'<h2 id="calibration">{escape(s["title"])}</h2>', f'<p class="made">{_code(made(s))}</p>',
           "<table><thead><tr>" + "".join(f"<th>{_code(c)}</th>" for c in header(s)) + "</tr></thead><tbody>"]
    out += ["<tr>" + "".join(f"<td>{_code(c)}</td>" for c in row) + "</tr>" for row in cells(s)]
    out += ["</tbody></table>", f"<h3>{escape(WHY_TITLE)}</h3>", "<ul>"]
    out += [f"<li><b>{escape(label)}</b> {_code(text)}</li>" for label, text in misses(s)] or ["<li>nothing</li>"]
    return out + ["</ul>", f"<p>{_code(met_line(s))}</p>"]
