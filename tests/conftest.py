"""Root of the test suite: puts this folder on sys.path so every area's tests share `polling.py`.

Every `flipwalker serve` a test starts keeps its e-stop and command ids under $XDG_STATE_HOME: point that at
a folder of this run's own, never at the user's."""

import os
import tempfile


def pytest_configure(config):
    os.environ["XDG_STATE_HOME"] = tempfile.mkdtemp(prefix="flipwalker-test-state-")
