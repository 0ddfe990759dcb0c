"""Floor 5: every number of the paper this project can compute, beside the paper's value.

`reproduce` gathers the rows: the design model (flipwalker.design) for Section III, measured twin runs
(flipwalker.experiments) for Table 1's speeds and Section IV-C's cost of transport, Table 2 as data, and the
experiments the twin cannot run yet, listed with what is missing. Each row carries the paper's value, ours,
their difference and a one-line cause or status. The paper's values come from `flipwalker.paper`, its one
transcription; an "ours" value always comes from a Design, the design model or a twin run, never from it.
`markdown` (report.markdown) renders the rows as docs/reproduction.md and `stale` finds what a committed
copy no longer matches. Units at this edge: mm, g, deg, BL/s, J, W.
"""

from __future__ import annotations

import math

from flipwalker import paper, protocol
from flipwalker.design import transport
from flipwalker.design.params import PRESETS, Design
from flipwalker.design.report import EXPLANATION, climbing_section, flip_section
from flipwalker.experiments.harness import of
from flipwalker.experiments.step import APPROACHES
from flipwalker.report import causes
from flipwalker.report.cooperation import coop_runs, section_iv_b
from flipwalker.report.markdown import markdown, stale, windows  # noqa: F401 (the report's public face)

COMMAND = "flipwalker report --out docs/reproduction.md"

FULL, QUICK = 2.5, 0.5  # m of floor per twin run: the paper's 10 body lengths; a short run for tests
CLIMB_SEARCH = {False: (0.01, 0.0005), True: (0.02, 0.004)}  # ledge scan step and bisection resolution, m
STEP_SEARCH = {False: (APPROACHES, 0.01, 0.001), True: (APPROACHES[1:3], 0.02, 0.005)}  # approaches,
# step scan and resolution, m
CAUSE = {
    "input": "input: the Design preset's value, checked against the printed table",
    "drive": "TT motor datasheet curve through the assumed TB6612FNG driver, 60 mm wheels",
    "stacked": "the paper's driving mode drags b behind a; here the `stack` command has flipped b onto a first "
               "(one flip, not in the run) and the same drive carries it: docs/stacked-driving.md",
}
NOT_THE_PAPERS = "b carried on a, a mode the paper does not have"


def _row(section, quantity, unit, paper, ours, kind, status):
    """One comparison. kind: input (a Design field), model (design model), twin (a twin run), data (another
    robot's figure, nothing of ours to compare), missing (not reproduced yet)."""
    both = isinstance(paper, (int, float)) and isinstance(ours, (int, float))
    diff = ours - paper if both else None
    rel = diff / paper if both and paper else None
    return {"section": section, "quantity": quantity, "unit": unit, "paper": paper, "ours": ours,
            "difference": diff, "relative": rel, "kind": kind, "status": status}


def _input(section, quantity, unit, paper, ours):
    same = math.isclose(paper, ours, rel_tol=1e-9, abs_tol=1e-9)
    return _row(section, quantity, unit, paper, ours, "input", CAUSE["input"] if same else
                "input differs from the printed table: this Design is not the paper's preset")


def twin_runs(design: Design, distance: float, seed: int = 0, progress=None) -> dict:
    """Flip-walk and drive `design` over `distance` m of floor: {"flip": RunResult, "operated": RunResult,
    "drive": RunResult, "drive_stacked": RunResult}, "operated" the flip-walk with the paper's operator between
    flips (the profile's fitted wait, else Fig. 5's: causes.pause), "flip" the robot's own, "drive_stacked" the drive
    with b carried on a (a mode the paper does not have: docs/stacked-driving.md).

    progress(label, done, total) after each flip (total None: until the distance) or drive tick (metres).
    """
    from flipwalker import experiments

    wait = causes.pause()[0]
    return {"flip": experiments.run_flip(design, seed=seed, distance=distance, operator=0.0,
                                       progress=_labelled(progress, f"{design.name}: flip-walk {distance:g} m")),
            "operated": experiments.run_flip(design, seed=seed, distance=distance, operator=wait, progress=_labelled(
                progress, f"{design.name}: flip-walk {distance:g} m, an operator {wait:.2g} s between flips")),
            "drive": experiments.run_drive(design, distance=distance, seed=seed,
                                         progress=_labelled(progress, f"{design.name}: drive {distance:g} m")),
            "drive_stacked": experiments.run_drive(design, distance=distance, seed=seed, stacked=True, progress=_labelled(
                progress, f"{design.name}: drive {distance:g} m stacked"))}


def twin_climb(design: Design, quick: bool, seed: int = 0, progress=None) -> dict:
    """The twin's climbing experiments for `design`, coarser with `quick`: {"reach": experiments.static_reach,
    "ledge": experiments.measured_climbing_height, "step": experiments.highest_step, "anywhere": climb_step's
    highest from random approaches (report/obstacles.py)}."""
    from flipwalker import experiments
    from flipwalker.report import obstacles

    scan, resolution = CLIMB_SEARCH[quick]
    approaches, step_scan, step_resolution = STEP_SEARCH[quick]
    return {"reach": experiments.static_reach(design),
            "ledge": experiments.measured_climbing_height(design, seed, scan, resolution,
                                            _labelled(progress, f"{design.name}: climbing flips from ledges")),
            "step": experiments.highest_step(design, seed, approaches, step_scan, step_resolution,
                                        _labelled(progress, f"{design.name}: walks up steps")),
            "anywhere": obstacles.step_from_anywhere(design, quick, seed,
                                                     _labelled(progress, f"{design.name}: climb_step up steps"))}


def _ledge_row(section: str, paper_h: float, ledge: dict, reach: dict, model_h_mm: float) -> dict:
    """The twin's climbing flip from a ledge (experiments.measured_climbing_height) beside h_trial and eq. (3)."""
    quantity = "climbing height h: twin (eq. (3)'s flip from a ledge) vs h_trial"
    h, failed = ledge["climb_height_m"], ledge["failed_height_m"]
    runs = f"{len(ledge['runs'])} seeded runs, h measured on the settled pose"
    upright = next((r["upright_height_m"] for r in ledge["runs"] if r["climb_height_m"] == h), None)
    why = protocol.failure_reason(ledge["failure"] or "")
    if h is None:
        return _row(section, quantity, "mm", paper_h, None, "missing",
                    f"the twin's climbing flip fails even from a flush ledge ({why}; {runs})")
    limit = "no failure up to the deepest ledge" if failed is None else f"fails at {1e3 * failed:.1f} mm ({why})"
    limit += windows(ledge["lower_failures"], "ledges of ")
    at_upright = "" if upright is None else f"; the hinge stood at {1e3 * upright:.1f} mm as the segment passed upright"
    from flipwalker.experiments.climb import SLOW_SERVO

    static = "the slow push found no bracket" if None in (reach["upright_m"], reach["short_m"]) else (
        f"pushed slowly ({SLOW_SERVO:g} rad/s, legs at the gait's push angle) the segment came "
        f"upright with the hinge at {1e3 * reach['upright_m']:.1f} mm and not at {1e3 * reach['short_m']:.1f} mm, "
        f"against eq. (3)'s {1e3 * reach['eq3_m']:.1f} mm at that angle")
    why_not_eq_3 = (f"{static}; at the servo's speed the flip's kinetic energy carries it on (paper-errata.md)"
                    if 1e3 * h > model_h_mm else f"{static}; not explained yet")
    return _row(section, quantity, "mm", paper_h, 1e3 * h, "twin",
                f"twin: the gait's step from flat; {limit}{at_upright}; eq. (3) gives {model_h_mm:.1f} mm: "
                f"{why_not_eq_3} ({runs})")


def _step_row(section: str, paper_h: float, step: dict) -> dict:
    """The highest step the plain cycle walks onto (experiments.highest_step) beside h_trial."""
    quantity = "highest step flip-walked onto from the floor (twin) vs h_trial"
    tries = ", ".join(f"{1e3 * a:g} mm short → " + ("none" if v is None else f"{1e3 * v:.1f} mm")
                      for a, v in step["by_approach"].items())
    runs = f"{len(step['runs'])} seeded runs; highest step by start: {tries}"
    if step["height_m"] is None:
        return _row(section, quantity, "mm", paper_h, None, "missing", f"missing: the plain cycle walks onto no step ({runs})")
    fails = "" if step["failed_height_m"] is None else \
        f", fails at {1e3 * step['failed_height_m']:.1f} mm ({protocol.failure_reason(step['failure'])})"
    fails += windows(step["lower_failures"])
    return _row(section, quantity, "mm", paper_h, 1e3 * step["height_m"], "twin",
                f"twin: the plain 4-step cycle from {1e3 * step['approach_m']:g} mm short of the face{fails}; "
                f"the paper does not say whether h_trial is the step or the hinge height ({runs})")


def _labelled(progress, label):
    """An experiment's progress(done, total) callback that reports to progress(label, done, total)."""
    return None if progress is None else (lambda done, total: progress(label, done, total))


def table_1(key: str, design: Design, runs: dict, model: dict, climbing: dict) -> list[dict]:
    """Table 1 for one model: dimensions, d, L, weight (inputs), h by eq. (3) and by the twin (`climbing`:
    twin_climb), speeds from the twin and the design model (`model`: its `flip_section`)."""
    from flipwalker.report import obstacles

    p, s = {k: v.value for k, v in paper.TABLE_1[key].items()}, f"Table 1, Model {key}"
    rows = [_input(s, q, u, p[k], v) for q, u, k, v in (
        ("length (one segment, 1 BL: E8)", "mm", "length", design.segment_length * 1e3), ("width", "mm", "width", design.width * 1e3),
        ("height", "mm", "height", design.height * 1e3), ("d (servo offset)", "mm", "d", design.servo_offset * 1e3),
        ("L (leg length)", "mm", "L", design.leg_length * 1e3), ("weight", "g", "weight", design.mass * 1e3))]
    climb = climbing_section(design.with_(trial=None))  # eq. (3) alone: the trial is compared from the paper
    explanation = EXPLANATION["above" if p["h_trial"] > climb["climbing_height_mm"] else "below"]
    rows.append(_row(s, "climbing height h: eq. (3) vs h_trial", "mm", p["h_trial"], climb["climbing_height_mm"],
                     "model", climb["explanation"] or explanation))
    rows += [_ledge_row(s, p["h_trial"], climbing["ledge"], climbing["reach"], climb["climbing_height_mm"]),
             _step_row(s, p["h_trial"], climbing["step"]),
             obstacles.step_row(s, p["h_trial"], climbing["anywhere"], climb["climbing_height_mm"], _row)]
    flip, drive = runs["flip"], runs["drive"]
    rows.append(_row(s, "maximum flipping speed (twin)", "BL/s", p["flip_speed"], flip.speed_bl_per_s, "twin",
                     causes.run_status(flip, causes.flip_cause(design, flip))))
    operated = runs["operated"]
    rows.append(_row(s, "flipping speed with the paper's operator (twin)", "BL/s", p["flip_speed"],
                     operated.speed_bl_per_s, "twin", causes.run_status(operated, causes.operator_cause(operated))))
    bound = model["flip_walk_bound_bl_s"]
    rows.append(_row(s, "flip-walk speed bound (design model: 4 flips + return strokes)", "BL/s",
                     p["flip_speed"], bound, "model",
                     "flip ODE at the servo curve plus return strokes, 2 BL per cycle; no settling, no pauses"))
    rows.append(_row(s, "maximum motor-driving speed (twin)", "BL/s", p["drive_speed"], drive.speed_bl_per_s,
                     "twin", causes.run_status(drive, f"{CAUSE['drive']}; {causes.fitted()}")))
    stacked = runs["drive_stacked"]
    rows.append(_row(s, f"motor-driving speed stacked (twin; {NOT_THE_PAPERS})", "BL/s", None,
                     stacked.speed_bl_per_s, "twin", causes.run_status(stacked, CAUSE["stacked"])))
    return rows


def section_iii_b(key: str, f: dict) -> list[dict]:
    """Section III-B from the design model (`flip_section`): cut-off angle, minimum torque, the margins."""
    s = f"Section III-B, Model {key}"
    printed = (f"the paper prints the work condition and the coupling, no value; the servo's stall torque "
               f"{f['servo_stall_torque_nm']:g} N m is the DS3225 datasheet's")
    return [_row(s, "gamma at leg cut-off, d sin(gamma) = L sin(theta_max - gamma)", "deg", None, f["gamma_deg"],
                 "model", printed),
            _row(s, "minimum flip torque, tau_m theta_max >= m g r (1 - sin gamma)", "N m", None,
                 f["min_flip_torque_nm"], "model", printed),
            _row(s, "servo margin over it (stall / minimum)", "x", None, f["torque_margin"], "model",
                 "paper: the prototype flips, i.e. margin > 1" if f["torque_margin"] > 1 else
                 "below 1: this design could not flip, unlike the paper's prototype"),
            _row(s, "torque to lift a flat segment off (errata E6)", "N m", None, f["lift_off_torque_nm"],
                 "model", "ours: the paper's condition credits the whole stroke; lifting from rest binds first"),
            _row(s, "servo margin over lift-off", "x", None, f["lift_off_margin"], "model",
                 "paper: the prototype lifts off, i.e. margin > 1" if f["lift_off_margin"] > 1 else
                 "below 1: the servo could not lift a segment from rest")]


def section_iv_c(design: Design, runs: dict) -> list[dict]:
    """Section IV-C: cost of transport flipping and driving, the energies behind it, the idle draw."""
    s = "Section IV-C, cost of transport, Model L"
    predicted = {p.mode: p for p in transport.predictions(PRESETS["L"], transport.PAPER_DISTANCE)}
    rows = [_row(s, "idle power (input to the twin's power model)", "W", paper.IDLE_POWER.value, design.idle_power,
                 "input", "input: measured by the paper, used as is")]
    for mode, run in (("flipping", runs["flip"]), ("flipping with the paper's operator", runs["operated"]),
                      ("driving", runs["drive"])):
        p = predicted["driving" if mode == "driving" else "flipping"]
        idle = run.idle_energy_j
        scale = run.distance_m / p.distance  # the paper's energies over the distance the twin covered
        cause = (f"twin {run.speed_bl_per_s:.2f} vs paper {p.speed / PRESETS['L'].segment_length:.2f} BL/s: "
                 f"idle {idle:.0f} J vs {p.idle_energy * scale:.0f} J, motors {run.energy_j - idle:.0f} J vs "
                 f"{(p.energy - p.idle_energy) * scale:.0f} J; {causes.fitted()}")
        rows += [_row(s, f"CoT {mode} (twin)", "-", p.cot, run.cost_of_transport, "twin",
                      causes.run_status(run, cause)),
                 _row(s, f"energy {mode} over the run (paper: E = CoT m g d)", "J", p.energy * scale,
                      run.energy_j, "twin",
                      f"paper's figure from its CoT by eq. (17), over the twin's {run.distance_m:.2f} m"),
                 _row(s, f"of it idle, {mode} ({paper.IDLE_POWER.value:g} W x run time)", "J", p.idle_energy * scale, idle,
                      "twin", "paper's run time from Table 1's speed; the twin's from its own run"),
                 _row(s, f"mean power {mode}", "W", p.mean_power, run.energy_j / run.sim_seconds, "twin",
                      "paper's derived: energy over 2.5 m at Table 1's speed")]
    stacked, drive = runs["drive_stacked"], runs["drive"]
    rows.append(_row(s, f"CoT driving stacked (twin; {NOT_THE_PAPERS})", "-", None, stacked.cost_of_transport, "twin",
                     causes.run_status(stacked, f"{CAUSE['stacked']}; {stacked.speed_bl_per_s:.2f} BL/s and "
                                 f"{stacked.energy_j:.0f} J beside the flat drive's {drive.speed_bl_per_s:.2f} BL/s "
                                 f"and {drive.energy_j:.0f} J: no shell dragging")))
    return rows


def table_2(design: Design, runs: dict) -> list[dict]:
    """Table 2 as data; FlipWalker's rows with the twin's CoT and the Design's mass beside the paper's."""
    s, rows = "Table 2, CoT and weight", []
    for peer in paper.TABLE_2:
        name = f"{peer.name} ({peer.note})" if peer.note else peer.name
        cot = peer.cot_low if peer.cot_low == peer.cot_high else f"{peer.cot_low:g} - {peer.cot_high:g}"
        if peer.name != "FlipWalker":
            rows.append(_row(s, f"{name}: CoT, {peer.mass:g} kg", "-", cot, None, "data", "data: another robot"))
            continue
        run = runs["operated" if peer.note == "flipping" else "drive"]
        rows.append(_row(s, f"{name}: CoT (twin)", "-", cot, run.cost_of_transport, "twin",
                         "the twin's run of Section IV-C" + (", with the paper's operator" if peer.note == "flipping" else "")))
    rows.append(_row(s, "FlipWalker: weight", "kg", paper.table_2("FlipWalker", "flipping").mass, design.mass, "input",
                     f"input; Table 2 rounds Table 1's {paper.TABLE_1['L']['weight'].value:g} g to "
                     f"{paper.table_2('FlipWalker', 'flipping').mass:g} kg"))
    return rows


TERRAIN_TRIALS = {  # the twin's other terrains: what the paper's prototype did there (Section IV-A, IV-B; the
    # trial surfaces have their own tables: report.trials)
    "gap": f"crossed {paper.GAP.value:g} mm (Fig. 5)",
    "step": f"climbed h_trial {paper.TABLE_1['L']['h_trial'].value:g} mm (L)", "frame": "crossed by two robots (Fig. 8)",
}
TERRAIN_TRIES = {False: (4, 5), True: (1, 1)}  # (flip-walking cycles, seeds) per terrain: full report, --quick


def terrain_runs(design: Design, cycles: int, seeds: range, progress=None) -> dict:
    """Flip-walk `cycles` cycles on each terrain of TERRAIN_TRIALS once per seed, each seed a drawn robot
    (harness.drawing; the seed also lays out the stones); {terrain: [RunResult per seed]}."""
    from flipwalker import experiments
    from flipwalker.experiments.harness import drawing

    with drawing():
        return {t: [experiments.run_flip(design, cycles=cycles, seed=seed, terrain=t,
                                       progress=_labelled(progress, f"{design.name}: flip-walk on {t}, seed {seed}"))
                    for seed in seeds]
                for t in TERRAIN_TRIALS}


PASS_RUNS = 0.8  # share of the seeded walks that must walk every flip ...
PASS_ADVANCE = 0.9  # ... with a median advance of at least this share of 2 segment lengths a cycle


def traversed(tries: list, cycles: int, segment_length: float) -> bool:
    """The pass criterion of a terrain: PASS_RUNS of the seeded walks walk every flip, and the median advance
    is at least PASS_ADVANCE of the kinematic 2 segment lengths a cycle (what the floor gives)."""
    done = sum(r.outcome == protocol.DONE for r in tries)
    advance = sorted(r.distance_m for r in tries)[len(tries) // 2]
    return done >= PASS_RUNS * len(tries) and advance >= PASS_ADVANCE * 2 * segment_length * cycles


def terrains(runs: dict, cycles: int, segment_length: float) -> list[dict]:
    """The twin's plain flip-walk on each terrain beside what the paper's prototype did there: how many
    drawn robots walked every flip, the median advance (one seed says little on random stones), and whether
    that passes as traversed."""
    s = "Terrains, plain flip-walk in the twin, Model L"
    rows = []
    for t, tries in runs.items():
        done = [r for r in tries if r.outcome == protocol.DONE]
        advance = sorted(r.distance_m for r in tries)[len(tries) // 2]
        first = next((r for r in tries if r.outcome != protocol.DONE), None)
        failure = "" if first is None else f"; drawn robot {first.seed}: {first.outcome}"
        verdict = "traversed" if traversed(tries, cycles, segment_length) else "not traversed"
        rows.append(_row(s, f"{t}: forward advance (median)", "m", TERRAIN_TRIALS[t], advance, "twin",
                         f"{verdict} (pass: {PASS_RUNS:.0%} of the runs walk every flip and the median advance is "
                         f"{PASS_ADVANCE:.0%} of 2 segment lengths a cycle); "
                         f"{of(len(done), len(tries), 'drawn robots')} walked all {4 * cycles} flips{failure}; ground "
                         f"friction and softness are typical values, not measured"))
    return rows


def registered(designs: dict, seed: int = 0, progress=None) -> dict:
    """{section: rows} of every registered experiment that names a paper figure (experiments.spec.PaperFigure):
    run at its defaults on each preset the paper prints it for, its measure beside the paper's value."""
    from flipwalker.experiments.registry import EXPERIMENTS

    sections = {}
    for e in EXPERIMENTS.values():
        if e.paper is None:
            continue
        for key, printed in e.paper.values.items():
            result = e.run(designs[key], e.defaults(), seed)
            value = result.value()
            sections.setdefault(e.paper.section, []).append(_row(
                e.paper.section, f"{e.measure.label}, Model {key}", e.measure.unit, printed.value,
                None if value is None else value * e.measure.factor, "twin",
                f"`flipwalker run {e.name}` at its defaults, seed {seed}: {result.outcome}"))
            if progress is not None:
                progress(f"{e.name}, Model {key}", 1, 1)
    return sections


def reproduce(designs: dict | None = None, quick: bool = False, seed: int = 0, progress=None,
              seconds: dict | None = None, workers: int | None = None, calibration=None, drawn: int = 0) -> dict:
    """Every row, by section, as one JSON-ready dict. designs: {"S": Design, "L": Design} (default the presets).

    quick: 0.5 m runs instead of the paper's 2.5 m, one cycle on one seed per terrain instead of four cycles
    on five seeds, one seed per terrain trial instead of five, and a coarser climbing search (for tests; the
    figures are then rougher). seconds, a dict, gets each section's title: the wall seconds of the runs its
    rows read (runs two sections read count in both); the rows carry no time, so a seed's rows stay the same.
    workers: processes the twin runs share (report.jobs; None: every core, 1: this process); the same rows.
    calibration: a profile's NAME|FILE: the data get "calibration_columns" too (report.calibration, on `drawn`).
    """
    from flipwalker.report import calibration as columns, obstacles, trials
    from flipwalker.report.jobs import run_jobs

    designs = {**PRESETS, **(designs or {})}
    distance = QUICK if quick else FULL
    cycles, tries = TERRAIN_TRIES[quick]
    jobs = {"coop": (coop_runs, designs["L"], seed), "surfaces": (trials.trial_runs, designs["L"], quick, seed),
            "ground": (terrain_runs, designs["L"], cycles, range(seed, seed + tries)),
            "gaps": (obstacles.gap_runs, designs["L"], quick, seed), "registered": (registered, designs, seed)}
    for key in ("L", "S"):
        jobs.update({f"climbs {key}": (twin_climb, designs[key], quick, seed),
                     f"runs {key}": (twin_runs, designs[key], distance, seed)})
    jobs.update(columns.jobs(calibration, seed, drawn))  # issue 19's three columns, with --calibration only
    done, took = run_jobs(jobs, progress, workers)
    runs, climbs = ({key: done[f"{kind} {key}"] for key in ("S", "L")} for kind in ("runs", "climbs"))
    ground, surfaces, gaps, coop = done["ground"], done["surfaces"], done["gaps"], done["coop"]
    flips = {key: flip_section(designs[key]) for key in ("S", "L")}
    sections, reads = {}, {}
    for key in ("S", "L"):
        sections[f"Table 1, Model {key}"] = table_1(key, designs[key], runs[key], flips[key], climbs[key])
        reads[f"Table 1, Model {key}"] = (f"runs {key}", f"climbs {key}")
    for key in ("S", "L"):
        sections[f"Section III-B, Model {key}"] = section_iii_b(key, flips[key])
    sections["Section IV-C, cost of transport, Model L"] = section_iv_c(designs["L"], runs["L"])
    sections["Section IV-A, the gap, Model L"] = obstacles.section_iv_a(gaps, _row)
    sections["Section IV-B, two robots, Model L"] = section_iv_b(coop, _row)
    sections["Table 2, CoT and weight"] = table_2(designs["L"], runs["L"])
    reads.update({"Section IV-C, cost of transport, Model L": ("runs L",), "Section IV-A, the gap, Model L": ("gaps",),
                  "Section IV-B, two robots, Model L": ("coop",), "Table 2, CoT and weight": ("runs L",),
                  "Terrains, plain flip-walk in the twin, Model L": ("ground",)})
    sections["Terrains, plain flip-walk in the twin, Model L"] = terrains(ground, cycles, designs["L"].segment_length)
    trial = trials.trial_sections(surfaces, designs["L"].name)
    sections.update(trial)
    more = done["registered"]
    sections.update(more)
    reads.update(dict.fromkeys(more, ("registered",)))
    sections["Not reproduced yet"] = trials.claims(surfaces)  # the rows that stood here, measured now
    reads.update(dict.fromkeys([*trial, "Not reproduced yet"], ("surfaces",)))
    if seconds is not None:  # Section III-B reads the design model only
        seconds.update({t: sum(took[k] for k in reads.get(t, ())) for t in sections})
    command = COMMAND + (" --quick" if quick else "") + (f" --seed {seed}" if seed else "")
    from flipwalker.experiments.harness import conditions
    from flipwalker.versions import versions

    return {"command": command, "quick": quick, "seed": seed, "versions": versions(),
            "calibration": conditions().profile,  # the profile the twin ran (report --calibration), None: datasheet
            "distance_m": distance, "sections": [{"title": t, "rows": r} for t, r in sections.items()],
            **columns.data(calibration, seed, drawn, done, took)}
