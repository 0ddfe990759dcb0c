"""`flipwalker calibrate`: fit a calibration profile (sim.profile) to measurements, with Optuna's TPE over the
sweep engines (calibration.fit), and write it as the JSON every `run --calibration` takes."""

from flipwalker.calibration.fit import Fit, fit, goals

__all__ = ["Fit", "fit", "goals"]
