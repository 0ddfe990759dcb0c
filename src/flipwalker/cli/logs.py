"""`--log run.mcap`, `--log run.rrd` and `--csv run.csv` of a twin run, `serve --log DIR --foxglove`: the
options' checks and the Recorder behind them."""

from __future__ import annotations

from pathlib import Path

from flipwalker.cli.errors import fail


LOG_SUFFIXES = {".mcap": "mcap", ".rrd": "rrd"}  # --log's file name -> open_recorder's sink: Foxglove, Rerun


def open_logs(logs, csv: Path | None, metadata: dict):
    """A flipwalker.recording.Recorder into the files asked for (`logs`: the --log paths, at most one .mcap
    and one .rrd), or None when none is; one line, exit 2, for a wrong suffix, a kind given twice, a folder
    that does not exist, a file that cannot be written or a package missing."""
    files = {}
    for path in logs or ():
        kind = LOG_SUFFIXES.get(path.suffix.lower())
        if kind is None:
            fail(f"--log {path}: the file name must end in .mcap (Foxglove) or .rrd (Rerun)")
        if kind in files:
            fail(f"--log {path}: a second {path.suffix.lower()} file (one .mcap and one .rrd at most)")
        files[kind] = path
    if csv is not None:
        if csv.suffix.lower() != ".csv":
            fail(f"--csv {csv}: the file name must end in .csv")
        files["csv"] = csv
    if not files:
        return None
    for kind, path in files.items():
        if not path.parent.is_dir():
            fail(f"{'--csv' if kind == 'csv' else '--log'} {path}: no folder {path.parent}")
    from flipwalker.recording import RecordingError, open_recorder

    try:
        return open_recorder(metadata=metadata, **files)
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
