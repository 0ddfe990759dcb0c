"""`--log run.mcap` and `--csv run.csv` of a twin run: the options' checks and the Recorder behind them."""

from __future__ import annotations

from pathlib import Path

from flipwalker.cli.errors import fail


def open_logs(log: Path | None, csv: Path | None, metadata: dict):
    """A flipwalker.recording.Recorder into the files asked for, or None when neither is; one line, exit 2,
    for a wrong suffix, a folder that does not exist or a package missing."""
    if log is None and csv is None:
        return None
    for option, path, suffix in (("--log", log, ".mcap"), ("--csv", csv, ".csv")):
        if path is None:
            continue
        if path.suffix.lower() != suffix:
            fail(f"{option} {path}: the file name must end in {suffix}")
        if not path.parent.is_dir():
            fail(f"{option} {path}: no folder {path.parent}")
    from flipwalker.recording import RecordingError, open_recorder

    try:
        return open_recorder(mcap=log, csv=csv, metadata=metadata)
    except RecordingError as e:
        fail(str(e))
