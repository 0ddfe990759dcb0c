"""`flipwalker calibrate`: fit a calibration profile (sim.profile) to measurements (the paper's, measured targets,
or a recording: calibration.goals), with Optuna's TPE over the sweep engines (calibration.fit), and write it as
the JSON every `run --calibration` takes."""

from flipwalker.calibration.fit import Fit, fit
from flipwalker.calibration.goals import goals

__all__ = ["Fit", "fit", "goals"]
