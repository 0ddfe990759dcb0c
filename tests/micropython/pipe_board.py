"""The twin's end of run.mjs's --pipe: a SITL board (flipwalker.sitl) on the twin, whose Pin, PWM and I2C
MicroPython's pipe_machine makes and calls by handle, whose ticks it reads and whose clock its sleeps move
in lockstep; the walk it makes (pipe_walk) is measured as `flipwalker sitl --walk` measures its own."""

import errno
import json
import os
import subprocess
import tempfile
import types

import wasm
from flipwalker.experiments.harness import Measured
from flipwalker.sitl import ground
from flipwalker.sitl.session import Session


class Dispatch:
    """Answers one request of pipe_machine's on `session`'s board; `result` once the walk said it is done."""

    def __init__(self, session):
        self.session, self.objects, self.requests = session, [], 0
        self.counters = types.SimpleNamespace(flips_ok=0, flips_failed=0)
        self.run = ground.Walked(session.twin, session.design, session.seed, session.trial, lambda: self.counters)
        self.start = self.result = None

    def _value(self, value):
        return self.objects[value["handle"]] if isinstance(value, dict) else value

    def __call__(self, request):
        what, rest = request[0], request[1:]
        self.requests += 1
        board = self.session.board
        if what == "new":
            kind, args, kwargs = rest
            made = getattr(board.machine, kind)(*map(self._value, args), **{k: self._value(v) for k, v in kwargs.items()})
            self.objects.append(made)
            return len(self.objects) - 1
        if what == "call":
            handle, name, args = rest
            value = getattr(self.objects[handle], name)(*map(self._value, args))
            return list(value) if isinstance(value, (bytes, bytearray)) else value
        if what == "ticks_ms":
            return board.time.ticks_ms()
        if what == "sleep_ms":
            return board.time.sleep_ms(rest[0])
        if what == "start":
            self.start = Measured(self.run)
            return None
        outcome, flips, self.counters.flips_ok, self.counters.flips_failed = rest  # "done"
        self.result = self.start.result("flip", flips / 4.0, outcome).as_dict()
        return None

    def answer(self, line):
        try:
            return {"value": self(json.loads(line))}
        except OSError as error:
            return {"kind": "OSError", "error": [error.errno or errno.EIO]}
        except (ValueError, TypeError) as error:
            return {"kind": "ValueError", "error": [str(error)]}


def walk(design, seed=0):
    """Walk one cycle inside MicroPython on a SITL board on the twin (lockstep); (run flat's result dict or
    None, the finished node process)."""
    with Session(design, seed=seed, lockstep=True) as session:
        dispatch = Dispatch(session)
        asks_r, asks_w = os.pipe()
        answers_r, answers_w = os.pipe()
        here = os.path.dirname(os.path.abspath(__file__))
        args = [wasm.node(), str(wasm.RUNNER), "--mount", "%s:/" % session.folder,
                "--mount", "%s/pipe_machine.py:/pipe/pipe_machine.py" % here,
                "--mount", "%s/pipe_walk.py:/pipe/pipe_walk.py" % here, "--path", "/pipe",
                "--pipe", "%d,%d" % (asks_w, answers_r), "--setup", "import pipe_machine; "
                "sys.modules['machine'] = pipe_machine", "pipe_walk"]
        with tempfile.TemporaryFile("w+") as out:
            process = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, text=True, cwd=wasm.HERE,
                                       pass_fds=(asks_w, answers_r))
            os.close(asks_w)
            os.close(answers_r)
            try:
                with os.fdopen(asks_r) as asks, os.fdopen(answers_w, "w") as answers:
                    for line in asks:
                        answers.write(json.dumps(dispatch.answer(line)) + "\n")
                        answers.flush()
                process.wait(timeout=60)
            finally:
                if process.poll() is None:
                    process.kill()
                    process.wait()
            out.seek(0)
            process.output = out.read()
        if dispatch.result is not None:
            dispatch.result["pipe"] = {"requests": dispatch.requests}
        return dispatch.result, process
