"""Running code inside MicroPython 1.27's WebAssembly port under node (run.mjs), for the MicroPython tests
and benchmarks/firmware.py alike: finding node, installing the port once (npm ci), and one run."""

import shutil
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent
RUNNER = HERE / "run.mjs"
PORT = HERE / "node_modules" / "@micropython" / "micropython-webassembly-pyscript"


class Missing(Exception):
    """What this machine lacks to run MicroPython under node; the message says what to install."""


def node():
    """The path of node, with the MicroPython port installed beside run.mjs; Missing if it cannot be."""
    found, npm = shutil.which("node"), shutil.which("npm")
    if found is None or npm is None:
        raise Missing("node and npm are needed to run MicroPython (WebAssembly); install nodejs")
    if not PORT.is_dir():
        done = subprocess.run([npm, "ci", "--prefix", str(HERE), "--no-audit", "--no-fund"],
                              capture_output=True, text=True, timeout=300)
        if done.returncode != 0:
            raise Missing("npm ci failed: " + (done.stderr.strip().splitlines() or ["?"])[-1])
    return found


def run(args, timeout=120):
    """`node run.mjs ARGS...` (see run.mjs for --mount, --path, --setup and MODULE), finished."""
    return subprocess.run([node(), str(RUNNER)] + list(args), capture_output=True, text=True, timeout=timeout,
                          cwd=HERE)
