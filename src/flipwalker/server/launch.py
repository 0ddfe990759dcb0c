"""`flipwalker serve` in a child process, for scripts that drive the served twin from outside it.

The server prints its panel URL as the first line on stdout once it listens (with `--port 0`, the free
port it was given); this reads that line, so callers never guess ports or sleep.
"""

import os
import subprocess
import sys
import tempfile


class LaunchError(RuntimeError):
    """`flipwalker serve` exited or printed something else before it listened."""


def serve(*args):
    """Start `flipwalker serve --port 0 ARGS`; returns (process, base URL ending in '/')."""
    errors = tempfile.TemporaryFile("w+")  # a pipe nobody reads could fill up and stall the server
    process = subprocess.Popen([sys.executable, "-m", "flipwalker", "serve", "--port", "0", *args],
                               stdout=subprocess.PIPE, stderr=errors, text=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1"})
    line = process.stdout.readline()
    if "http://" not in line:
        process.kill()
        process.wait()
        errors.seek(0)
        raise LaunchError("flipwalker serve did not start: %s %s" % (line.strip(), errors.read().strip()))
    errors.close()  # the child keeps its own handle
    return process, line.split()[-1].split("#")[0]
