"""Floor 2: the gait, its state estimation and the command layer. MicroPython-safe (see body.py)."""

from flipwalker import protocol

GAIT_DT = 1.0 / protocol.GAIT_HZ  # s of body time per gait tick: the twin's runs, the Gymnasium env, the recorders
