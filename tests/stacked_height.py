"""An experiment from outside flipwalker, for tests/test_registry.py: how high the robot stands stacked
after one step of the gait, beside Table 1's 100 mm. Importing it registers it."""

from flipwalker import paper
from flipwalker.experiments import Run
from flipwalker.experiments.registry import register
from flipwalker.experiments.spec import Experiment, Measure, Option, PaperFigure
from flipwalker.sim.model import geometry


def stacked_height(design, options, seed):
    run = Run(design, seed=seed)
    outcome = run.command({"cmd": "step", "direction": "forward"}, timeout=options["timeout_s"])
    top = max(run.twin.segment_pose(s)[0][2] for s in "ab") + geometry(design).thickness / 2
    return STACKED.result({"stacked_height_m": top, "sim_seconds": run.twin.now()}, outcome)


STACKED = register(Experiment(
    "stacked_height", (Option("timeout", "timeout_s", float, 20.0, "s", 1.0, "the step's time limit", low=0.0,
                              high=60.0),),
    (("stacked_height_m", "float64"), ("sim_seconds", "float64")),
    Measure("stacked_height_m", "stacked height", "mm", 1e3), stacked_height,
    "stand stacked after one step and measure the top",
    paper=PaperFigure("Registered: stacked height", {k: paper.TABLE_1[k]["height"] for k in ("S", "L")})))
