"""The gap's near edge in the onboard camera's frame, and its distance by the pinhole model (issue 22).

The camera (sim/model.py, camera 'onboard') sits inside segment a's front rounded end, 0.6 of the end's
radius ahead of the end's centre and half the radius above the segment's mid-plane: for Model L 6.4 mm
behind the front and 29 mm above the ground, looking straight ahead along a's x axis with a 70 degree
vertical field of view. Segment a rests nose up on its wheels (about 1.1 degrees), so the frame's bottom
row looks 33.9 degrees down and the nearest ground it sees is 43 mm ahead of the camera, 37 mm ahead of
the front: the 5-30 mm window in which cross_gap must start is out of sight (docs/gap-edge.md).

The detector is classical and numpy only. Every column of the grey image's middle half is averaged into
one profile per row; the edge is the lowest row below the horizon (plus a margin) where the profile steps
by more than a threshold between the rows two apart: from the deck the robot stands on to whatever lies
beyond it (the far platform's wall, the gap). The lowest, not the strongest, because the far wall's top
makes a step as strong a few rows higher. The step's row is refined to a fraction of a pixel by a
parabola through the step's three values. Its distance: the ray through the row's centre, tilted by the
camera's pitch, meets the level ground (the deck) at h / tan(depression).
"""

from __future__ import annotations

import math

import numpy as np

STEP_MIN = 6.0  # grey levels (0-255) between rows two apart that count as an edge (the twin's: about 12)
HORIZON_MARGIN = 6  # rows below the horizon the search starts (the far floor and the sky meet above it)


def profile(frame: np.ndarray) -> np.ndarray:
    """The mean grey level of each row of an (H, W, 3) uint8 frame, over its middle half of columns."""
    w = frame.shape[1]
    grey = frame[:, w // 4: w - w // 4].astype(np.float64).mean(axis=2)
    return grey.mean(axis=1)


def focal_px(height: int, fovy: float) -> float:
    """The focal length in pixels of a frame `height` rows high with vertical field of view `fovy` rad."""
    return 0.5 * height / math.tan(0.5 * fovy)


def horizon_row(height: int, fovy: float, pitch: float) -> float:
    """The row (0 at the top, fractional) of the horizon for a camera pitched `pitch` rad nose up."""
    return 0.5 * height - focal_px(height, fovy) * math.tan(pitch)


def edge_row(frame: np.ndarray, fovy: float, pitch: float, step_min: float = STEP_MIN) -> float | None:
    """The row (fractional, 0 at the top) of the nearest edge on level ground below the horizon, or None
    where no step of `step_min` grey levels lies below the horizon (the edge is out of the frame, or there
    is none)."""
    p = profile(frame)
    rows = len(p)
    steps = np.abs(p[2:] - p[:-2])  # steps[i] is centred on row i + 1
    top = int(math.ceil(horizon_row(rows, fovy, pitch))) + HORIZON_MARGIN
    for i in range(len(steps) - 1, max(top - 1, 0) - 1, -1):  # from the bottom up
        if steps[i] < step_min:
            continue
        while i - 1 >= 0 and steps[i - 1] > steps[i]:  # climb to this step's peak
            i -= 1
        if 0 < i < len(steps) - 1:
            a, b, c = steps[i - 1], steps[i], steps[i + 1]
            bend = a - 2.0 * b + c
            shift = 0.5 * (a - c) / bend if bend < 0 else 0.0
        else:
            shift = 0.0
        return i + 1.0 + max(-0.5, min(0.5, shift))
    return None


def ground_distance(row: float, rows: int, fovy: float, pitch: float, height: float) -> float | None:
    """Horizontal metres from the camera to where the ray through `row` (its centre) meets level ground
    `height` m below the camera, for a camera pitched `pitch` rad nose up; None at or above the horizon."""
    below_axis = math.atan((row + 0.5 - 0.5 * rows) / focal_px(rows, fovy))
    depression = below_axis - pitch
    if depression <= 1e-6:
        return None
    return height / math.tan(depression)


def nearest_ground(rows: int, fovy: float, pitch: float, height: float) -> float:
    """Horizontal metres from the camera to the nearest ground the frame's bottom row sees."""
    return ground_distance(rows - 1.0, rows, fovy, pitch, height)

