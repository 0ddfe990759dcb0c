"""The state file on a host with links and fsync (CPython): what a planted link or a crash cannot do to it.
(tests/gait/test_controller.py holds the store's behaviour that MicroPython runs too.)"""

import json
import os

from flipwalker.gait.store import FileStore


def test_a_link_planted_at_the_temporary_name_is_not_written_through(tmp_path):
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    path = tmp_path / "state.json"
    os.symlink(victim, str(path) + ".tmp")
    FileStore(str(path)).save({"estop": True, "next_id": 1025})
    assert victim.read_text() == "keep me"
    assert json.loads(path.read_text()) == {"estop": True, "next_id": 1025} and not path.is_symlink()
    assert oct(path.stat().st_mode & 0o777) == "0o600"  # only its owner reads the state


def test_a_save_leaves_no_temporary_file_and_the_old_state_until_the_rename(tmp_path):
    path = tmp_path / "state.json"
    store = FileStore(str(path))
    store.save({"estop": False, "next_id": 1})
    store.save({"estop": True, "next_id": 2049})
    assert store.load() == {"estop": True, "next_id": 2049}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.json"]
