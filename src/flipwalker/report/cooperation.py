"""Section IV-B's cooperative climbs (Figs. 7, 8) for the report: two robots in one world, beside one alone."""

from __future__ import annotations

from flipwalker import paper


def coop_runs(design, seed: int = 0, progress=None) -> dict:
    """experiments.coop.coop_trial at the paper's stage and frame: {"stage": dict, "frame": dict};
    progress(label, done, total) as coop_trial reports it."""
    from flipwalker.experiments.coop import coop_trial
    from flipwalker.report import _labelled

    return {kind: coop_trial(design, kind, seed=seed, progress=_labelled(progress, f"{design.name}: two robots, {kind}"))
            for kind in ("stage", "frame")}


def alone(single: list) -> str:
    """One robot's walks at the obstacle ([approach m, climbed, outcome]) in a clause."""
    climbed = [f"{1e3 * a:g}" for a, up, _ in single if up]
    if climbed:
        return f"one robot alone climbs it (from {', '.join(climbed)} mm short of the face)"
    return f"one robot alone does not, from any of {len(single)} starts ({single[-1][2]})"


def assistant(r: dict) -> str:
    """Where a cooperative try (experiments.coop.CoopResult's dict) left the assistant, in a clause."""
    from flipwalker.experiments.coop import FOLLOW

    tried = any(name == FOLLOW for _, name, _, _, _ in r["phases"])
    return ("the assistant follows alone" if r["assistant_up"] else
            "the assistant, alone, stays below" if tried else "the assistant stays below as the ramp")


def _how(r: dict) -> str:
    """One cooperative try in a clause: who ended where, in how long, and the planner's timeline."""
    climber = (f"the climber lies on top over a {r['ramp']} assistant" if r["success"]
               else f"the climber did not get up ({r['outcome']})")
    timeline = "; ".join(f"{start:g}-{end:g} s {('assistant', 'climber')[robot]}: {name}"
                         for robot, name, start, end, _ in r["phases"])
    return f"{climber}, {assistant(r)}, {r['sim_seconds']:.1f} s: {timeline}"


def section_iv_b(runs: dict, row) -> list[dict]:
    """The rows: the paper's stage, the lowest stage one robot fails (where it climbs the paper's), the frame.
    `row` is the report's row maker; 'ours' is the height two robots climbed, 0 where the climber did not."""
    s = "Section IV-B, two robots, Model L"
    planner = ("the twin: two robots in one world, each its own gait; a planner from their sensed poses, "
               "drives and flips and the obstacle's height, no simulator state")
    stage, frame = runs["stage"], runs["frame"]
    rows = [row(s, "elevated stage climbed by two robots (twin; 0: not climbed)", "mm", paper.STAGE.value,
                1e3 * stage["height_m"] if stage["success"] else 0.0, "twin",
                f"{_how(stage)}; {alone(stage['single_robot'])}; {planner}")]
    low = stage["lowest_failed"]
    if low is not None:
        rows.append(row(s, "lowest stage one robot alone fails, climbed by two (twin; 0: not climbed)", "mm",
                        paper.STAGE.value, 1e3 * low["height_m"] if low["coop"]["success"] else 0.0, "twin",
                        f"the paper's 80 mm is just above Model L's 78 mm trial, and one twin robot climbs it: "
                        f"found by stages 5 mm apart, past failures until two in a row fail, then bisecting to 1 mm; "
                        f"{alone(low['single_robot'])}; {_how(low['coop'])}"))
    rows.append(row(s, "slotted wood frame climbed by two robots (twin; 0: not climbed)", "mm", paper.FRAME.value,
                    1e3 * frame["height_m"] if frame["success"] else 0.0, "twin",
                    f"{_how(frame)}; {alone(frame['single_robot'])}; beams 40 mm wide with open 30 mm slots "
                    f"(the paper gives neither); the paper has the frame let one robot up ('allowing the robot to ascend')"))
    return rows
