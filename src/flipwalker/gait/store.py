"""What the command layer keeps across a restart: the e-stop latch and the next free command id.

`FileStore` writes them to a small JSON file (the robot's flash, the server's --state file); `Kept` is the
controller's bookkeeping over any store: ids reserved a block at a time (one write per ID_BLOCK commands,
so an id is never handed out twice, not even across a power cut), and an unreadable state latching the
e-stop, since nobody can know it was clear. MicroPython-safe (see body.py).
"""

ID_BLOCK = 1024  # command ids reserved in the state store at a time: one write per this many commands


class FileStore:
    """What must outlive a restart (the e-stop latch, the next free command id) as a small JSON file.

    Written to `path`.tmp and renamed, so a power cut mid-write leaves the old file or the new one."""

    def __init__(self, path):
        self.path = path

    def load(self):
        """The saved dict; {} when there is no file yet. ValueError if the file is unreadable or corrupt."""
        import json

        try:
            with open(self.path) as f:
                text = f.read()
        except OSError as error:
            if error.args and error.args[0] == 2:  # ENOENT: the first start
                return {}
            raise ValueError("%s: %s" % (self.path, error))
        try:
            state = json.loads(text)
        except ValueError as error:
            raise ValueError("%s is corrupt: %s" % (self.path, error))
        if not isinstance(state, dict):
            raise ValueError("%s is corrupt: not a JSON object" % self.path)
        return state

    def save(self, state):
        """Write `state` to a new file beside the old one, flush it to the disk, rename it over the old one and
        flush the folder. The temporary name is removed first and then created exclusively, so whatever was
        planted there (a link to another file) is never written through."""
        import json
        import os

        tmp = self.path + ".tmp"
        try:
            os.remove(tmp)
        except OSError:
            pass
        if hasattr(os, "O_EXCL"):  # CPython: O_EXCL fails rather than follow a link planted since
            with os.fdopen(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "w") as f:
                f.write(json.dumps(state))
                f.flush()
                os.fsync(f.fileno())
        else:  # MicroPython: its littlefs on flash has no links; a file is on the flash once closed
            with open(tmp, "w") as f:
                f.write(json.dumps(state))
        os.rename(tmp, self.path)
        if hasattr(os, "O_DIRECTORY"):  # the rename, on the disk
            folder = os.open(os.path.dirname(os.path.abspath(self.path)), os.O_RDONLY | os.O_DIRECTORY)
            try:
                os.fsync(folder)
            finally:
                os.close(folder)


def fresh_start():
    """The first command id after a state nobody can read: past every id handed out before, as far as can be
    known. The clock in microseconds where it is set (a server's; the robot's once NTP set it), else (an
    ESP32 counts from 2000 at boot) a random start below 2**48; under 2**53 either way (a JSON number)."""
    import time

    if time.gmtime()[0] >= 2025:
        return time.time_ns() // 1000
    import os

    return int.from_bytes(os.urandom(6), "big") + 1


class Kept:
    """The e-stop latch (`estop`) and the command ids, restored from `store` (anything with load() and
    save(dict); None keeps them in memory only). `complain(text)` hears of trouble with the store: the
    controller shows it as its last error, and keeps running."""

    def __init__(self, store, complain):
        self.store = store
        self._complain = complain
        self.estop = False
        self.next_id = self._reserved = 1
        if store is not None:
            self._restore()
        self._save()

    def _restore(self):
        try:
            state = self.store.load()
            first = state.get("next_id", 1)
            estop = state.get("estop", False)
            if isinstance(first, bool) or not isinstance(first, int) or first < 1 or not isinstance(estop, bool):
                raise ValueError("state has no valid 'next_id' and 'estop'")
        except ValueError as error:  # we cannot know whether the e-stop was latched: latch it
            first, estop = fresh_start(), True  # nor which ids were handed out: start past them all
            self._complain("state unreadable (%s): emergency stop latched to be safe" % (error,))
        self.next_id = self._reserved = first
        self.estop = estop

    def _save(self):
        """Write the e-stop and reserve the next block of ids (before any of them is handed out); the error
        text where that failed, else None."""
        reserved = self.next_id + ID_BLOCK
        if self.store is None:
            self._reserved = reserved
            return None
        try:
            self.store.save({"estop": self.estop, "next_id": reserved})
            self._reserved = reserved
            return None
        except Exception as error:  # flash full, say: keep running, say so, try again at the next id
            self._reserved = self.next_id + 1
            self._complain("state not saved: %s" % (error,))
            return str(error) or type(error).__name__

    def take_id(self):
        """The next command id, never one handed out before."""
        if self.next_id >= self._reserved:
            self._save()
        self.next_id += 1
        return self.next_id - 1

    def latch(self, on):
        """Set the e-stop latch (True: latched), written at once; the error text where it could not be written
        (it holds in memory: until a restart), else None."""
        if self.estop != on:
            self.estop = on
            return self._save()
        return None
