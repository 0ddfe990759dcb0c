"""The rows every engine must give again: the tiny sweep (sweep_kit.tiny) run in this process."""

import pytest
from sweep_kit import tiny


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """The tiny sweep run in this process: the rows every engine must give again."""
    from flipwalker import sweeps

    return sweeps.run(tiny(n_legs=3), tmp_path_factory.mktemp("ref") / "r.parquet", workers=1)
