"""Create (or reuse) the project's virtual environment in `.venv` and install flipwalker into it.

Only the Python standard library is used here: this runs on a fresh machine with nothing but Python 3.11+.
A stamp file records which extras and which pyproject.toml were installed, so a second run skips pip.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / ".venv"


def venv_python() -> Path:
    """Path of the interpreter inside the project's virtual environment."""
    sub = "Scripts/python.exe" if os.name == "nt" else "bin/python"
    return VENV / sub


def ensure(extras: str) -> Path:
    """Make `.venv` hold flipwalker installed (editable) with `extras`; return its python."""
    if sys.version_info < (3, 11):
        sys.exit(f"flipwalker needs Python 3.11 or newer; this is {sys.version.split()[0]}")
    python = venv_python()
    if not python.exists():
        print(f"creating virtual environment in {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    stamp = VENV / f".flipwalker-installed-{extras.replace(',', '-')}"  # one per set of extras: no reinstall when alternating
    if stamp.exists() and stamp.read_text() == digest:
        return python
    print(f"installing flipwalker[{extras}] into {VENV} (first run only)", flush=True)
    for args in (["--upgrade", "pip"], ["-e", f"{ROOT}[{extras}]"]):
        if subprocess.run([str(python), "-m", "pip", "install", "-q", *args]).returncode != 0:
            sys.exit(f"pip could not install {' '.join(args)} (see its message above); nothing was marked done")
    stamp.write_text(digest)
    return python


def run(python: Path, args: list[str]) -> int:
    """Run `python args...` from the repository root and return its exit code.

    SIGTERM and SIGHUP sent to this process are passed on to the child (`kill PID` of scripts/run.py stops
    the server it started, instead of leaving it on its port); Ctrl-C reaches the child from the terminal
    itself, so this process waits for it to finish. If this process ends any other way, the child is
    terminated."""
    child = subprocess.Popen([str(python), *args], cwd=ROOT)
    forwarded = [getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name)]
    previous = {sig: signal.signal(sig, lambda sig, _frame: child.send_signal(sig)) for sig in forwarded}
    try:
        while True:
            try:
                code = child.wait()
                return 128 - code if code < 0 else code  # killed by signal N: the shell's 128 + N
            except KeyboardInterrupt:  # the terminal sent SIGINT to the child too: let it shut down
                continue
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if child.poll() is None:
            child.terminate()
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                child.kill()
