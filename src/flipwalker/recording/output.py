"""The file a recording writes through, so that a disk that fills (or any write error) ends it cleanly.

`Output` is a plain unbuffered file that never raises from `write`: the first OSError is kept in `error`, the
bytes on disk stop at `kept`, and what comes after is dropped (`lost`), so the writer above it (foxglove's MCAP
writer, the CSV rows) goes on without an error line per message and its owner ends the file where the disk
stopped. An MCAP file also needs room for its last chunk and its summary after the disk is full: with `spare`
the Output keeps that many bytes allocated past the file's end (Linux fallocate, FALLOC_FL_KEEP_SIZE: the
file's size does not change) and tops it up as the file grows; when the top-up finds the disk full, `error`
says so while the spare is still there to finish the file in, and `close` gives back what was not used.
Where the spare cannot be had (not Linux, a file system without fallocate, a file size limit: EFBIG) the
write itself fails and mcap_log repairs the file at its last whole record.

Tests model a disk by replacing `_write`, `_allocate` and `_truncate` (tests/recording/test_full_disk.py).
"""

from __future__ import annotations

import errno
import os
import stat
import sys
from pathlib import Path

FULL = (errno.ENOSPC, errno.EDQUOT)  # the disk, or this user's quota on it, is full
SPARE_STEP = 128 << 10  # the spare is topped up this much at a time


class RecordingStopped(Exception):
    """A sink whose file could not take more: it ended the file cleanly where the disk stopped, and stops.
    Its text is the one line that says what the file holds and why it stopped."""


def _fallocate():
    """fallocate(fd, offset, length) keeping the file's size, raising OSError; None where there is none."""
    if not sys.platform.startswith("linux"):
        return None
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        call = getattr(libc, "fallocate64", None) or libc.fallocate
    except (OSError, AttributeError):
        return None
    call.argtypes = (ctypes.c_int, ctypes.c_int, ctypes.c_int64, ctypes.c_int64)
    call.restype = ctypes.c_int
    keep_size = 1  # FALLOC_FL_KEEP_SIZE

    def allocate(fd, offset, length):
        if call(fd, keep_size, offset, length) != 0:
            code = ctypes.get_errno()
            raise OSError(code, os.strerror(code))

    return allocate


_write = os.write  # (fd, bytes) -> bytes written: replaced by tests that model a disk
_allocate = _fallocate()  # (fd, offset, length) or None: likewise
_truncate = os.ftruncate  # (fd, size): likewise


class Output:
    """`path` opened for writing (made, or emptied), unbuffered, for a writer that calls write/seek/flush (a
    file-like object as foxglove.open_mcap takes one); see the module docstring. `spare`: bytes to keep
    allocated past the end, plus one per `spare_share` bytes written (an MCAP summary grows with its file).
    OSError at once if the file cannot be made or the spare cannot be had on a full disk."""

    def __init__(self, path, spare: int = 0, spare_share: int = 256):
        self.path = Path(path)
        self.position = 0  # bytes the writer has written, dropped ones too: where it thinks it is
        self.kept = 0  # bytes on disk: position until a write fails
        self.error = None  # the first OSError of a write or of the spare's top-up: the file should end
        self.lost = False  # a write failed: bytes from `kept` on were dropped
        self.tag = None  # what the owner says the file holds so far; `marks` remember it per write
        self.marks = []  # (kept, tag) after each write that went through whole, one per change of tag (last 64)
        self._spare, self._share, self._allocated = spare, spare_share, 0  # _allocated: bytes allocated from 0
        self._reserving = bool(spare) and _allocate is not None
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_TRUNC | getattr(os, "O_BINARY", 0), 0o666)
        try:
            if self._reserving:
                self._reserve(at_open=True)
        except BaseException:
            self.discard()
            raise

    # -- what the writer calls -----------------------------------------------------------------------
    def write(self, data) -> int:
        size = len(data)
        if not self.lost:
            view, done = memoryview(data).cast("B"), 0
            while done < size:
                try:
                    done += _write(self.fd, view[done:])
                except OSError as error:
                    self.error = self.error or error
                    self.lost, self.kept = True, self.position + done
                    break
            else:
                self.kept = self.position + size
                if not self.marks or self.marks[-1][1] != self.tag:
                    self.marks = self.marks[-63:] + [(self.kept, self.tag)]
        self.position += size
        if self._reserving and not self.lost:
            self._reserve()
        return size

    def seek(self, offset: int, whence: int = os.SEEK_SET) -> int:
        """Where the writer is: seek(0, SEEK_CUR) or seek(position); the file is written straight through."""
        if (whence, offset) in ((os.SEEK_CUR, 0), (os.SEEK_SET, self.position)):
            return self.position
        raise OSError(errno.ESPIPE, "a recording is written straight through, without seeking back")

    def tell(self) -> int:
        return self.position

    def flush(self) -> None:
        """Nothing: every write has gone to the OS already."""

    # -- what the owner calls --------------------------------------------------------------------------
    def held(self, end: int):
        """The tag of the last whole write that ended at or before byte `end` (None: before any)."""
        tags = [tag for kept, tag in self.marks if kept <= end]
        return tags[-1] if tags else None

    def truncate(self, size: int) -> None:
        """Cut the file at `size` (no room needed); later writes go on from there (not a file: only that)."""
        try:
            _truncate(self.fd, size)
            os.lseek(self.fd, size, os.SEEK_SET)
        except OSError:
            pass  # a device (/dev/full): nothing to cut
        self.position = self.kept = size
        self.lost = False

    def close(self) -> None:
        """Give back the spare the file did not use (a truncate to its size frees the blocks past its end) and
        close it."""
        if self.fd is None:
            return
        try:
            if self._spare and not self.lost:
                _truncate(self.fd, self.kept)
        except OSError:
            pass
        finally:
            os.close(self.fd)
            self.fd = None

    def discard(self) -> None:
        """Close the file and remove it if it is one of its own (it could not be started: it is empty or cut);
        a link, or a device, stays."""
        self.close()
        try:
            if stat.S_ISREG(os.lstat(self.path).st_mode):
                self.path.unlink()
        except OSError:
            pass

    # -- the spare -------------------------------------------------------------------------------------
    def _reserve(self, at_open=False):
        """Keep spare + position / share bytes allocated past position. A full disk: at open an OSError,
        later `error` (the file should end now, in what is left of the spare, at least spare less one write).
        A file system that cannot allocate (EOPNOTSUPP, a device, a file size limit): no spare."""
        want = self.position + self._spare + self.position // self._share
        if self._allocated >= want:
            return
        try:
            _allocate(self.fd, self._allocated, want + SPARE_STEP - self._allocated)
            self._allocated = want + SPARE_STEP
        except OSError as error:
            self._reserving = False
            if error.errno in FULL:
                if at_open:
                    raise OSError(error.errno, "%s (a recording starts with %d KiB free, to end its file in)" % (
                        error.strerror, -(-(want + SPARE_STEP) >> 10))) from None
                self.error = self.error or error
