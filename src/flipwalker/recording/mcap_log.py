"""An MCAP file of a run, with Foxglove's well-known schemas (recording.topics), written by foxglove-sdk.

A write that fails (a full disk, a quota, a file size limit, an I/O error) ends the file cleanly where the
disk stopped, and publish() raises RecordingStopped once with one line saying what the file holds: the file
is written through a recording.output.Output that keeps a spare past its end, so on a full disk the last
chunk and the summary still fit and every frame up to the failure reads back, summary and index included;
where no spare could be had (or it ran out) the file is cut after its last whole record and ended there
(DataEnd and Footer, no summary: an MCAP reader reads it front to back), holding the frames before that
record's end. Chunks are written whole (disable_seeking), so every record before the failure is whole.
"""

from __future__ import annotations

import os
import struct
from pathlib import Path

from flipwalker.recording.channels import Frame
from flipwalker.recording.output import Output, RecordingStopped

CHUNK = 256 << 10  # uncompressed bytes of a chunk (foxglove's default 1 MiB: 8 s of a twin's run, this 2 s)
SPARE = 512 << 10  # bytes kept free past the file: its last chunk with its indexes, and the summary's start
MAGIC = b"\x89MCAP0\r\n"
DATA_END = 0x0F
HEAD = struct.Struct("<BQ")  # a record's opcode and length
END = struct.pack("<BQI", DATA_END, 4, 0) + struct.pack("<BQQQI", 0x02, 20, 0, 0, 0) + MAGIC  # no CRC, no summary


class McapLog:
    """Writes every Frame published to it into `path` (overwritten), onboard camera frames included; see the
    module docstring for a write that fails. `frames`: how many it was given."""

    camera = True  # it wants the onboard camera's JPEGs

    def __init__(self, path, metadata: dict | None = None):
        import foxglove
        from foxglove.mcap import MCAPWriteOptions

        from flipwalker.recording.topics import Topics
        from flipwalker.versions import versions

        self.path = Path(path)
        self.frames, self.stopped = 0, None  # stopped: the line publish() raised, once the file ended early
        self._first = self._writer = None
        self._file = Output(self.path, spare=SPARE)  # OSError on a full disk: the caller's one line
        try:
            self._context = foxglove.Context()
            self._writer = foxglove.open_mcap(self._file, context=self._context,
                                              writer_options=MCAPWriteOptions(disable_seeking=True, chunk_size=CHUNK))
            if metadata:
                self._writer.write_metadata("flipwalker", {k: str(v) for k, v in metadata.items()})
            self._writer.write_metadata("versions", {k: str(v) for k, v in versions().items()})  # what it ran on
            if self._file.error is not None:  # the header and the metadata went out at once
                raise self._file.error
            self._topics = Topics(self._context)
        except BaseException:
            if self._writer is not None:
                self._writer.close()  # into a file that drops it
            self._file.discard()
            raise
        self._file.tag = (0, None)

    def publish(self, frame: Frame) -> None:
        """Log the frame; RecordingStopped (once) when the file had to end, after ending it."""
        if self.stopped is not None:
            return
        self._topics.log(frame)
        self.frames += 1
        self._first = frame.stamp_ns if self._first is None else self._first
        self._file.tag = (self.frames, frame.stamp_ns)
        if self._file.error is not None:
            raise RecordingStopped(self._end())

    def close(self) -> None:
        """Finish the file (its summary and index); nothing is readable before. RecordingStopped when that
        write failed (the file is ended where the disk stopped, as publish would)."""
        if self._file.fd is None:
            return
        if self._file.error is None:
            self._writer.close()
            if not self._file.lost:  # all of it went out (a spare that could not be topped up is no loss)
                self._file.close()
                return
        raise RecordingStopped(self._end())

    def _end(self) -> str:
        """End the file after a write error (see the module docstring); the one line that says so."""
        file = self._file
        try:
            self._writer.close()  # the rest of the chunk and the summary: into the spare, or dropped
        except RuntimeError:
            pass  # foxglove's own error: the file below says what it holds
        frames, stamp, how = self.frames, file.tag[1], "reads back whole"
        if file.lost:
            frames, stamp, ended = self._repair()
            how = "reads back front to back (its last chunk and summary did not fit)" if ended else \
                "has whole records but no end (its end did not fit either: mcap recover reads it)"
        file.close()
        seconds = 0.0 if stamp is None or self._first is None else (stamp - self._first) / 1e9
        what = "its first %d frames (%.2f s)" % (frames, seconds) if frames else "no frames"
        self.stopped = "recording stopped: %s holds %s and %s; writing more failed: %s" % (
            self.path, what, how, file.error)
        return self.stopped

    def _repair(self):
        """Cut the file after its last whole record (or its DataEnd, if the summary was under way) and end
        it there: (frames it holds, the last one's stamp, whether its end could be written)."""
        file = self._file
        offset, data_end = len(MAGIC), False
        while offset + HEAD.size <= file.kept:
            opcode, length = HEAD.unpack(os.pread(file.fd, HEAD.size, offset))
            if offset + HEAD.size + length > file.kept:
                break
            offset += HEAD.size + length
            if opcode == DATA_END:
                data_end = True
                break
        frames, stamp = file.held(offset) or (0, None)
        file.truncate(offset)
        file.write(END[HEAD.size + 4:] if data_end else END)
        ended = not file.lost
        if not ended:
            file.truncate(offset)  # no room even for those 50 bytes: whole records, unended
        return frames, stamp, ended
