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
        import json
        import os

        with open(self.path + ".tmp", "w") as f:
            f.write(json.dumps(state))
        os.rename(self.path + ".tmp", self.path)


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
            first, estop = 1, True
            self._complain("state unreadable (%s): emergency stop latched to be safe" % (error,))
        self.next_id = self._reserved = first
        self.estop = estop

    def _save(self):
        """Write the e-stop and reserve the next block of ids (before any of them is handed out)."""
        reserved = self.next_id + ID_BLOCK
        if self.store is None:
            self._reserved = reserved
            return
        try:
            self.store.save({"estop": self.estop, "next_id": reserved})
            self._reserved = reserved
        except Exception as error:  # flash full, say: keep running, say so, try again at the next id
            self._reserved = self.next_id + 1
            self._complain("state not saved: %s" % (error,))

    def take_id(self):
        """The next command id, never one handed out before."""
        if self.next_id >= self._reserved:
            self._save()
        self.next_id += 1
        return self.next_id - 1

    def latch(self, on):
        """Set the e-stop latch (True: latched), written at once."""
        if self.estop != on:
            self.estop = on
            self._save()
