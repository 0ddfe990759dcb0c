"""The scalar channels of a run as CSV, one row per gait tick, for people without Foxglove (SI units)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from flipwalker.recording.channels import SCALARS, Frame


def _cell(value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return repr(value)  # round-trips exactly
    return value


class CsvLog:
    """Writes one row per Frame into `path` (overwritten): the columns of channels.SCALARS."""

    camera = False

    def __init__(self, path):
        self.path = Path(path)
        self._file = open(self.path, "w", newline="")
        self._writer = csv.writer(self._file)
        self._writer.writerow([name for name, _ in SCALARS])

    def publish(self, frame: Frame) -> None:
        self._writer.writerow([_cell(get(frame)) for _, get in SCALARS])

    def close(self) -> None:
        self._file.close()
