"""Create (or reuse) the project's virtual environment in `.venv` and install flipwalker into it from the lock.

Only the Python standard library is used here: this runs on a fresh machine with nothing but Python 3.11+.
What goes in is `requirements.lock` (every package of every extra pinned with its hashes, made by uv's
compiler: README, Development): the part of it that the chosen extras need, then flipwalker itself with
`--no-deps`, so every machine measures and tests on the same set. A stamp file records which extras, lock
and pyproject.toml were installed, so a second run skips pip.
"""

from __future__ import annotations

import hashlib
import os
import re
import signal
import subprocess
import sys
import tempfile
import tomllib
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / ".venv"
LOCK = ROOT / "requirements.lock"


def venv_python() -> Path:
    """Path of the interpreter inside the project's virtual environment."""
    sub = "Scripts/python.exe" if os.name == "nt" else "bin/python"
    return VENV / sub


def canonical(name: str) -> str:
    """A distribution name as the lock and pip compare it (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def locked(text: str) -> dict[str, dict]:
    """The lock's entries by canonical name: {"block": its lines (pin, marker, hashes), "version",
    "marker" (or ""), "via": the names that need it, "direct": whether flipwalker itself names it}.
    One name can have several entries (a version per Python), so the values are lists."""
    entries: dict[str, list] = {}
    current = None
    for line in text.splitlines():
        pin = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)\s*(?:;\s*([^\\]*?))?\s*\\?$", line)
        if pin:
            current = {"block": [line], "version": pin.group(2), "marker": (pin.group(3) or "").strip(),
                       "via": set(), "direct": False}
            entries.setdefault(canonical(pin.group(1)), []).append(current)
        elif current is not None and line.startswith("    --hash"):
            current["block"].append(line)
        elif current is not None and re.match(r"^\s+#\s+(via\s+)?\S", line):
            parent = re.sub(r"^\s+#\s+(via\s+)?", "", line).strip()
            if parent != "via":
                current["direct"] |= parent.startswith("flipwalker")
                current["via"].add(canonical(parent.split()[0]))
    return entries


def wanted(extras: str) -> set[str]:
    """Canonical names flipwalker with `extras` asks for directly, from pyproject.toml."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    specs = list(project["dependencies"])
    for extra in filter(None, extras.split(",")):
        specs += project["optional-dependencies"][extra]
    return {canonical(re.split(r"[\s<>=!~;\[]", s, maxsplit=1)[0]) for s in specs}


def requirements_for(extras: str, lock_text: str) -> str:
    """The lock's lines for what `extras` need: the direct names and, to a fixpoint, whatever a needed
    package needs (the lock's "via" notes), each with its hashes."""
    entries = locked(lock_text)
    need = wanted(extras) & set(entries)
    grew = True
    while grew:
        more = {name for name, blocks in entries.items() if any(b["via"] & need for b in blocks)} - need
        need |= more
        grew = bool(more)
    return "\n".join("\n".join(b["block"]) for name in sorted(need) for b in entries[name]) + "\n"


def pip(python: Path, *args: str) -> None:
    """`python -m pip install -q ARGS`, or exit with one line saying what failed."""
    if subprocess.run([str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check", *args]).returncode:
        sys.exit(f"pip could not install {' '.join(args)} (see its message above); nothing was marked done")


def ensure(extras: str) -> Path:
    """Make `.venv` hold flipwalker (editable) with `extras`, from the lock; return its python."""
    if sys.version_info < (3, 11):
        sys.exit(f"flipwalker needs Python 3.11 or newer; this is {sys.version.split()[0]}")
    python = venv_python()
    if not python.exists():
        print(f"creating virtual environment in {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    lock = LOCK.read_text()
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes() + lock.encode()).hexdigest()
    stamp = VENV / f".flipwalker-installed-{extras.replace(',', '-')}"  # one per set of extras: no reinstall when alternating
    if stamp.exists() and stamp.read_text() == digest:
        return python
    print(f"installing flipwalker[{extras}] into {VENV} from {LOCK.name} (first run only)", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        part = Path(tmp) / "requirements.txt"
        part.write_text(requirements_for(extras, lock))
        pip(python, "--require-hashes", "--no-deps", "-r", str(part))
    pip(python, "--no-deps", "-e", str(ROOT))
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
