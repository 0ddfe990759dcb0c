"""The firmware as the board runs it: `flipwalker firmware build`'s folder, imported as MicroPython would
import it from the flash, its main.main() run until the board halts, booted again after a reset.

The bundle's own modules (main, app, body, clock, config, drivers, microdot under lib/) are imported from
the folder afresh at every boot, with the board's `machine`, `network` and `time` in sys.modules, the folder
as the working directory (main.py opens config.json and state.json there), and stdout as the serial console.
Its flipwalker/ (protocol, gate, gait) is this process's own: the same bytes, which check_shared proves,
since one process holds one `flipwalker`. What those names meant before comes back afterwards.
"""

import asyncio
import contextlib
import importlib
import json
import os
import sys
from pathlib import Path

from flipwalker import firmware_build
from flipwalker.sitl.board import Halt
from flipwalker.sitl.loop import BoardPolicy

FAKED = ("machine", "network")


def build(folder, design, port, token=None):
    """Bundle the firmware into `folder` for `design` (its gait in config.json) serving on `port`; returns
    (token, settings as the board's config.load gives them)."""
    report = firmware_build.build(folder, token=token, settings={"port": port}, design=design)
    check_shared(folder)
    config = firmware_build.firmware_config()
    given = json.loads((Path(folder) / "config.json").read_text())
    return report["token"], config["validate"](config["merged"](given))


def check_shared(folder):
    """RuntimeError unless the bundle's flipwalker/ files are byte for byte the ones this process imports."""
    shared = Path(folder) / "flipwalker"
    for path in sorted(shared.rglob("*.py")):
        mine = firmware_build.PACKAGE / path.relative_to(shared)
        if not mine.is_file() or mine.read_bytes() != path.read_bytes():
            raise RuntimeError("the bundle's %s differs from %s: rebuild it from this checkout" % (path, mine))


class Serial:
    """The board's serial console: what the firmware prints, each line marked as the board's, on `out`."""

    def __init__(self, out, mark="board| "):
        self.out, self.mark, self._fresh = out, mark, True

    def write(self, text):
        for piece in text.splitlines(True):
            self.out.write((self.mark if self._fresh else "") + piece)
            self._fresh = piece.endswith("\n")
        return len(text)

    def flush(self):
        self.out.flush()


def own_names(folder):
    """The top-level module names the bundle brings besides flipwalker/: its .py files, packages, lib/."""
    names = set(FAKED)
    for root in (Path(folder), Path(folder) / "lib"):
        for entry in root.iterdir():
            if entry.suffix == ".py" or (entry.is_dir() and any(entry.glob("*.py"))):
                names.add(entry.stem)
    return names - {"flipwalker", "lib"}


def _forget(names):
    """Drop every module under `names` from sys.modules; {name: module} of what was there."""
    gone = {n: m for n, m in sys.modules.items() if n.split(".")[0] in names}
    for name in gone:
        del sys.modules[name]
    return gone


@contextlib.contextmanager
def installed(folder, board, serial):
    """The bundle importable as on the board, its prints on `serial`, for the duration."""
    names = own_names(folder)
    before, path, cwd = _forget(names), list(sys.path), os.getcwd()
    sys.path[:0] = [str(folder), str(Path(folder) / "lib")]
    os.chdir(folder)
    try:
        with contextlib.redirect_stdout(serial):
            yield names
    finally:
        os.chdir(cwd)
        sys.path[:] = path
        _forget(names)
        sys.modules.update(before)


def boot(board, names):
    """Import main.py afresh as the board boots (every module of the bundle anew) under MicroPython's
    `time`, which clock.py binds; CPython's comes back once the import is done."""
    _forget(names)
    sys.modules["machine"], sys.modules["network"] = board.machine, board.network
    host = sys.modules["time"]
    sys.modules["time"] = board.time
    try:
        return importlib.import_module("main")
    finally:
        sys.modules["time"] = host


def run(folder, board, ground=(), serial=None, after_reset=()):
    """Run the firmware's main.main() on `board` until it halts for good (power off) or main returns;
    after a reset the board boots again. `ground`: coroutine functions started beside the firmware in its
    first event loop, `after_reset` in each after a reset. Returns the BoardPolicy (its `tasks` are the
    ground's)."""
    policy = BoardPolicy(board.clock, board, ground, after_reset)
    previous = asyncio.get_event_loop_policy()
    asyncio.set_event_loop_policy(policy)
    try:
        with installed(folder, board, Serial(serial or sys.stderr)) as names:
            while True:
                try:
                    boot(board, names).main()
                    return policy
                except Halt as halt:
                    if not halt.reboot:
                        return policy
                board.power_on()
    finally:
        asyncio.set_event_loop_policy(previous)
