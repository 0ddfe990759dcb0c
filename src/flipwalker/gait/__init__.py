"""Floor 2: the gait, its state estimation and the command layer. MicroPython-safe (see body.py)."""

GAIT_DT = 0.02  # s of body time per gait tick (50 Hz): the twin's runs, the Gymnasium env and the recorders
