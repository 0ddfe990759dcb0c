"""The tested set: what is installed is what requirements.lock pins (scripts/bootstrap and CI install from
it), and the lock covers everything pyproject.toml asks for. A figure measured here holds for that set."""

import sys
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.markers import Marker

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bootstrap import LOCK, canonical, locked, requirements_for, wanted  # noqa: E402

ALL = "sim,server,log,firmware,scale,dev,rerun"  # every extra: what scripts/test.py installs
OPTIONAL = "learn"  # torch (a CUDA build of several GB): neither scripts/test.py nor CI installs it


def only_for(extra: str, lock: str) -> set[str]:
    """The lock's names that only `extra` needs (its closure less every other extra's)."""
    others = ",".join(set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])
                      - {extra})
    return set(locked(requirements_for(extra, lock))) - set(locked(requirements_for(others, lock)))


def installed(name: str) -> bool:
    try:
        return bool(metadata.version(name))
    except metadata.PackageNotFoundError:
        return False


def applies(marker: str) -> bool:
    return not marker or Marker(marker).evaluate()


def test_every_installed_package_of_the_lock_is_the_locked_version():
    entries = locked(LOCK.read_text())
    skip = set() if installed("torch") else only_for(OPTIONAL, LOCK.read_text())  # checked where it is installed
    wrong = {}
    for name, blocks in entries.items():
        pins = [b["version"] for b in blocks if applies(b["marker"])]
        if not pins or name in skip:
            continue  # not for this Python or platform, or the learn extra is not installed
        try:
            have = metadata.version(name)
        except metadata.PackageNotFoundError:
            wrong[name] = (pins[0], None)
            continue
        if have != pins[0]:
            wrong[name] = (pins[0], have)
    assert not wrong, "installed differs from requirements.lock (locked, installed): %s" % wrong


def test_the_lock_pins_every_dependency_with_hashes():
    entries = locked(LOCK.read_text())
    assert wanted(ALL + "," + OPTIONAL) <= set(entries), wanted(ALL + "," + OPTIONAL) - set(entries)
    assert all(len(b["block"]) > 1 and all("--hash=sha256:" in line for line in b["block"][1:])
               for blocks in entries.values() for b in blocks)


def test_the_main_command_installs_only_what_its_extras_need():
    part = {canonical(line.split("==")[0]) for line in requirements_for("sim,server", LOCK.read_text()).splitlines()
            if "==" in line}
    assert {"mujoco", "fastapi", "numpy", "uvicorn"} <= part
    assert not part & {"dask", "playwright", "pytest", "pyarrow", "foxglove-sdk", "torch"}, part
