"""Floor 4: the paper's experiments as named, seeded, measured runs over the Twin and the shared gait.

One harness (`harness`: Run, the records, the search for the highest) and one module per experiment:
`walk` (flip-walking), `drive`, `cot` (cost of transport), `climb` (eq. (3)'s flip from a ledge),
`step` (up a step: the cycle, or the climb_step maneuver from anywhere), `gap` (the cross_gap maneuver,
Fig. 5), `terrain` (the trial surfaces and Fig. 6a's course: to a line in time, flipping or driving),
`coop` (two robots climb together, Figs. 7, 8). Each reports what the paper measures plus what the twin
knows (flips, joint error, simulated and wall time); the same seed gives the same numbers bit for bit.
"""

from flipwalker.experiments.climb import ClimbResult, measured_climbing_height, run_climb, slow_push, static_reach
from flipwalker.experiments.cot import cost_of_transport
from flipwalker.experiments.drive import run_drive
from flipwalker.experiments.gap import GapResult, gap_widths, placements, run_gap
from flipwalker.experiments.harness import Record, Run, RunResult
from flipwalker.experiments.step import APPROACHES, StepResult, highest_step, run_step
from flipwalker.experiments.terrain import TerrainResult, run_course, run_terrain
from flipwalker.experiments.walk import run_flip

__all__ = ["APPROACHES", "ClimbResult", "GapResult", "Record", "Run", "RunResult", "StepResult", "gap_widths",
           "placements", "run_gap",
           "cost_of_transport", "highest_step", "measured_climbing_height", "run_climb", "run_drive", "run_flip",
           "run_step", "slow_push", "static_reach", "TerrainResult", "run_course", "run_terrain"]
