"""The scalar channels of a run as CSV, one row per gait tick, for people without Foxglove (SI units).

Rows go out 64 KiB at a time through a recording.output.Output; a write that fails (a full disk) cuts the
file back to the last whole row written before it, and publish() or close() raises RecordingStopped once
with the line that says how many rows it holds.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from flipwalker.recording.channels import SCALARS, Frame
from flipwalker.recording.output import Output, RecordingStopped

BUFFER = 1 << 16  # characters of rows held before they are written


def _cell(value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return repr(value)  # round-trips exactly
    return value


class CsvLog:
    """Writes one row per Frame into `path` (overwritten): the columns of channels.SCALARS. `frames`: how many
    it was given."""

    camera = False

    def __init__(self, path):
        self.path = Path(path)
        self.frames, self.stopped = 0, None
        self._held = 0  # rows on disk
        self._file = Output(self.path)
        self._buffer = io.StringIO(newline="")
        self._writer = csv.writer(self._buffer)
        self._writer.writerow([name for name, _ in SCALARS])
        try:
            self._flush()
        except RecordingStopped:
            self._file.discard()
            raise OSError(self._file.error.errno, self._file.error.strerror) from None

    def publish(self, frame: Frame) -> None:
        if self.stopped is not None:
            return
        self._writer.writerow([_cell(get(frame)) for _, get in SCALARS])
        self.frames += 1
        if self._buffer.tell() >= BUFFER:
            self._flush()

    def close(self) -> None:
        if self._file.fd is None:
            return
        self._flush()
        self._file.close()

    def _flush(self):
        data = self._buffer.getvalue().encode()
        self._buffer.seek(0)
        self._buffer.truncate()
        start = self._file.kept
        self._file.write(data)
        if self._file.error is None:
            self._held = self.frames
            return
        self._file.truncate(start)  # back to the last whole row: no room needed
        self._file.close()
        what = "its first %d frames (rows)" % self._held if self._held else "no frames (its header only)"
        self.stopped = "recording stopped: %s holds %s and reads back whole; writing more failed: %s" % (
            self.path, what, self._file.error)
        raise RecordingStopped(self.stopped)
