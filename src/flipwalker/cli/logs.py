"""`--log run.mcap` and `--csv run.csv` of a twin run, `serve --log DIR --foxglove`: the options' checks and the
Recorder behind them."""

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


def open_serve_logs(folder: Path | None, live_port: int | None, metadata: dict, token: str, origins=()):
    """(Recorder, MCAP path or None) for `serve --log DIR` (a new file in DIR, made if missing) and/or
    `--foxglove` (a live server on 127.0.0.1:live_port for clients with `token`, from no Origin or an allowed
    one); (None, None) when neither is asked. One line, exit 2,
    for a folder that cannot be made, a busy port or a package missing."""
    if folder is None and live_port is None:
        return None, None
    path = None
    if folder is not None:
        import time

        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            fail(f"--log {folder}: cannot make the folder: {e.strerror or e}")
        stem = time.strftime("serve-%Y%m%d-%H%M%S")
        path, n = folder / (stem + ".mcap"), 1
        while path.exists():  # two starts in one second
            path, n = folder / ("%s-%d.mcap" % (stem, n)), n + 1
    from flipwalker.recording import RecordingError, open_recorder

    try:
        return open_recorder(mcap=path, live_port=live_port, metadata=metadata, live_token=token,
                             live_origins=origins), path
    except RecordingError as e:
        if path is not None:
            path.unlink(missing_ok=True)  # opened before the port turned out busy: no empty file left behind
        fail(str(e))
