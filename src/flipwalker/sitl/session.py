"""One SITL session: a fresh firmware bundle in a scratch folder, the twin, a board wired to both as the
bundle's config.json says, and the firmware run on it: serving until stopped, or walking through its API."""

import socket
import sys
import tempfile
from pathlib import Path

from flipwalker.sitl import bundle, faults, ground, maneuvers
from flipwalker.sitl.board import Board
from flipwalker.sitl.clock import BoardClock


def free_port(port=0):
    """`port` if nothing listens on it now (0: any such port), else OSError saying so; the firmware binds
    every interface, as on the robot, and would otherwise fail inside microdot's start_server."""
    with socket.socket() as probe:
        try:
            probe.bind(("", port))
        except OSError as error:
            raise OSError("port %d is taken (%s): give another --port" % (port, error.strerror)) from None
        return probe.getsockname()[1]


class Session:
    """The twin of `design` on `terrain` (seed: a physical trial unless not `spread`, as `run flat`), and
    the board with the firmware bundled for it, paced in lockstep or in real time at `speed`."""

    def __init__(self, design, terrain="floor", seed=0, lockstep=True, speed=1.0, port=None, spread=True):
        from flipwalker.sim import Twin
        from flipwalker.sim.trials import draw

        self.design, self.seed = design, seed
        self.trial = draw(seed) if spread else None
        self.twin = Twin(design=design, terrain=terrain, seed=seed, trial=self.trial)
        self.port = free_port(port or 0)
        self._scratch = tempfile.TemporaryDirectory(prefix="flipwalker-sitl-")
        self.folder = Path(self._scratch.name) / "board"
        self.token, self.settings = bundle.build(self.folder, design, self.port)
        self.clock = BoardClock(self.twin, lockstep, speed)
        self.board = Board(self.twin, self.clock, self.settings)

    def close(self):
        self._scratch.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def controller(self):
        """The firmware's Controller on the board now (read off its memory, as a debugger would)."""
        return sys.modules["app"]._robot["controller"]

    def run(self, ground_tasks=(), serial=None):
        """Run the firmware until the board powers off (or Ctrl-C); ground_tasks run in its event loop."""
        return bundle.run(self.folder, self.board, ground_tasks, serial)

    def walk(self, cycles, serial=None):
        """Walk `cycles` cycles through the firmware's API; run flat's result dict, plus "sitl": the board's
        side (requests made, boots, halts, the watchdog's longest wait)."""
        run = ground.Walked(self.twin, self.design, self.seed, self.trial, lambda: self.controller().sequencer)

        async def walked(link):
            return (await ground.walk(link, self.clock, run, cycles)).as_dict()

        return self._operated(walked, "the walk is over", serial)

    def maneuver(self, name, serial=None):
        """Maneuver `name` (sitl.maneuvers) through the firmware's API, on a twin built on its world
        (maneuvers.world); its twin experiment's result dict, plus "sitl"."""
        async def done(link):
            await link.ready(self.clock)
            return await maneuvers.OPERATORS[name](self, link)

        return self._operated(done, "the maneuver is over", serial)

    def _operated(self, operator, why, serial):
        """Run the firmware with `operator(link)` (a coroutine function: an HTTP client of its API) in its
        event loop, until the operator's done (then the board powers off, `why`); its result, plus "sitl"."""
        link = ground.Link(self.port, self.token, self.board.radio)
        done = {}

        async def operate():
            try:
                done["result"] = await operator(link)
            finally:
                self.board.power_off(why)

        _raise_failed(self.run([operate], serial))
        if "result" not in done:
            raise RuntimeError("the firmware stopped before the operator was done: %s"
                               % (self.board.halts or "main ended"))
        result = done["result"]
        result["sitl"] = self.facts(link)
        return result

    def fault(self, name, serial=None):
        """Inject fault `name` (sitl.faults.FAULTS) into a walk or a drive; what the firmware did about it."""
        link = ground.Link(self.port, self.token, self.board.radio)
        report = {"fault": name, "what": faults.FAULTS[name][0]}
        policy = bundle.run(self.folder, self.board, [lambda: faults.operate(self, link, name, report)], serial,
                            [lambda: faults.answer_after_reset(self, link, report)])
        _raise_failed(policy)
        return faults.summary(report, self.board)

    def facts(self, link):
        board = self.board
        return {"lockstep": self.clock.lockstep, "requests": link.requests, "boots": board.boots,
                "halts": board.halts, "watchdog_feeds": board.feeds,
                "longest_feed_gap_s": round(board.longest_gap_s, 6), "slips": self.clock.slips}


def _raise_failed(policy):
    """Raise the first error a ground task ended with (its loop stored it)."""
    for task in policy.tasks:
        if task.done() and not task.cancelled() and task.exception() is not None:
            raise task.exception()
