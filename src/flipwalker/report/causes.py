"""The one-line causes the report's twin rows carry: what set a figure, and on which robot (the datasheet
twin, or a calibration profile's: report --calibration)."""

from flipwalker import protocol
from flipwalker.design.params import Design


def flip_cause(design: Design, run) -> str:
    """What sets the twin's flip-walk speed: advance per cycle and time per flip (the paper gives neither)."""
    if not run.flips_ok:
        return "no flip completed"
    per_flip = run.sim_seconds / (run.flips_ok + run.flips_failed)
    return (f"twin: {run.advance_per_cycle_m / design.segment_length:.2f} BL per 4-flip cycle, {per_flip:.2f} s per flip; "
            "the paper gives neither its advance per cycle nor its flip timing")


def operator_cause(run) -> str:
    """How much of an operated run the operator took (experiments.operator)."""
    wait, where = pause()
    return (f"the paper's runs were teleoperated: an operator waits {wait:.2g} s between flips ({where}), "
            f"{run.operator_seconds:.0f} s of the run's {run.sim_seconds:.0f} s; the robot's own speed is the row above")


def pause() -> tuple:
    """(s, where from) the operator of the report's operated runs waits between flips: the calibration
    profile's fitted wait where it names one, else Fig. 5's (experiments.operator.paper_pause)."""
    from flipwalker.experiments.harness import conditions
    from flipwalker.experiments.operator import PAUSE_S, paper_pause

    wait = paper_pause(conditions().profile)
    return wait, "Fig. 5's waits between commands" if wait == PAUSE_S else "the calibration profile's fitted wait"


def fitted() -> str:
    """Whether the twin's robot is the datasheet's or a calibration profile's (report --calibration)."""
    from flipwalker.experiments.harness import conditions
    from flipwalker.sim.profile import DATASHEET

    profile = conditions().profile
    return ("nothing fitted" if profile in (None, DATASHEET) else
            "servos, motors and frictions as the calibration profile scales them (docs/calibration.md)")


def run_status(run, cause: str) -> str:
    """The row's status: its cause and where the run went, or why the run failed."""
    where = f"mean over {run.distance_m:.2f} m in {run.sim_seconds:.1f} s simulated, seed {run.seed}"
    return f"{cause} ({where})" if run.outcome == protocol.DONE else f"run failed: {run.outcome} ({where})"
