"""A sweep's rows on disk: a folder of small Parquet files, one per finished point, that pyarrow (and
pandas) read as one table (`pyarrow.parquet.read_table(folder)`).

A row is written as its point finishes (to a hidden temporary name, then renamed: a killed sweep leaves
whole rows or none), so Ctrl-C or a lost machine keeps every finished point, and a rerun runs only the
keys the folder lacks. `_sweep.json` names the experiment the folder holds; files starting with `_` or
`.` are not rows (pyarrow's datasets skip them too).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from flipwalker.experiments.registry import EXPERIMENTS
from flipwalker.sweeps.catalog import DESIGN_FIELDS, ROW_FIELDS, STATUS_FIELDS

MANIFEST = "_sweep.json"
PREFIX, SUFFIX = "point-", ".parquet"
DAMAGED = "_damaged"  # where a row that does not read back goes on resume (pyarrow skips "_" names)


class StoreError(ValueError):
    """The folder is not a sweep's, or holds another experiment's rows."""


def schema(experiment: str):
    """The pyarrow schema of one experiment's rows."""
    import pyarrow as pa

    e = EXPERIMENTS[experiment]
    kinds = {float: pa.float64(), int: pa.int64(), str: pa.string()}
    cols = [(c, pa.string()) for c in ROW_FIELDS] + [(f, pa.float64()) for f in DESIGN_FIELDS]
    cols += [(o.column, kinds[o.kind]) for o in e.options] + [("seed", pa.int64())]
    cols += [(c, getattr(pa, t)()) for c, t in e.outputs + STATUS_FIELDS]
    return pa.schema(cols)


def _said(conditions) -> str:
    """Conditions as a person reads them: 'the datasheet robot', 'drawn robots on a calibration'."""
    if not conditions:
        return "the datasheet robot, no spread"
    robot = "a calibration profile" if conditions.get("calibration") else "the datasheet robot"
    return ("drawn robots around " if conditions.get("spread") else "") + robot


class Store:
    """The rows of one experiment's sweep in `folder` (created if missing)."""

    def __init__(self, folder: Path, experiment: str, conditions: dict | None = None):
        """conditions: what every row ran under (points.Sweep.conditions); a folder of other ones is refused."""
        self.folder, self.experiment = Path(folder), experiment
        self.schema = schema(experiment)
        manifest = self.folder / MANIFEST
        if self.folder.exists() and not self.folder.is_dir():
            raise StoreError(f"{self.folder} is a file, not a sweep's folder of rows")
        if manifest.exists():
            try:
                data = json.loads(manifest.read_text())
                held = data["experiment"]
            except (ValueError, KeyError, TypeError, OSError) as e:
                raise StoreError(f"{manifest} is unreadable ({e}): not a sweep's folder") from e
            if held != experiment:
                raise StoreError(f"{self.folder} holds a {held} sweep, not {experiment}: give another folder")
            if data.get("conditions") != conditions:
                raise StoreError(f"{self.folder} holds rows run under {_said(data.get('conditions'))}, not "
                                 f"{_said(conditions)}: give another folder")
        elif self.folder.is_dir() and any(self.folder.iterdir()):
            raise StoreError(f"{self.folder} is a folder with other files in it, not a sweep's (no {MANIFEST})")
        else:
            try:
                self.folder.mkdir(parents=True, exist_ok=True)
                manifest.write_text(json.dumps({"experiment": experiment, "columns": self.schema.names,
                                                **({"conditions": conditions} if conditions else {})}) + "\n")
            except OSError as e:
                raise StoreError(f"cannot write in {self.folder}: {e.strerror or e}") from e

    def path(self, key: str) -> Path:
        return self.folder / f"{PREFIX}{key}{SUFFIX}"

    def keys(self) -> set:
        """The keys of the rows already written."""
        return {p.name[len(PREFIX):-len(SUFFIX)] for p in self.folder.glob(f"{PREFIX}*{SUFFIX}")}

    def set_aside_damaged(self) -> int:
        """Move every row file that does not read back as one row of this schema (truncated by a full disk or
        a copy, say) into DAMAGED, so its point runs again; how many were moved."""
        import pyarrow.parquet as pq

        moved = 0
        for key in sorted(self.keys()):
            path = self.path(key)
            try:
                meta = pq.read_metadata(path)
                whole = meta.num_rows == 1 and meta.schema.to_arrow_schema().names == self.schema.names
            except (OSError, ValueError):  # pyarrow's ArrowInvalid is a ValueError
                whole = False
            if not whole:
                (self.folder / DAMAGED).mkdir(exist_ok=True)
                os.replace(path, self.folder / DAMAGED / path.name)
                moved += 1
        return moved

    def write(self, row: dict) -> None:
        """Write one row whole, or not at all."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        final = self.path(row["key"])
        tmp = self.folder / f".{final.name}.{os.getpid()}.tmp"
        pq.write_table(pa.Table.from_pylist([row], schema=self.schema), tmp)
        os.replace(tmp, final)

    def read(self, keys=None) -> list[dict]:
        """The rows written (those of `keys` only, in that order, where given; missing ones left out)."""
        import pyarrow.dataset as ds

        have = self.keys()
        keys = sorted(have) if keys is None else [k for k in keys if k in have]
        if not keys:
            return []
        table = ds.dataset([str(self.path(k)) for k in keys], schema=self.schema, format="parquet").to_table()
        rows = {r["key"]: r for r in table.to_pylist()}
        return [rows[k] for k in keys]
