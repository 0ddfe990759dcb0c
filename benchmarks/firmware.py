"""The firmware bundle: every file's size, the totals, and the heap its import takes inside MicroPython.

Builds the bundle twice (`flipwalker firmware build`: once as .py, once with --mpy), prints each file's
shipped bytes in both, the totals and the panel's gzipped size, then boots each bundle's modules inside
MicroPython 1.27's WebAssembly port under node (tests/micropython/run.mjs, with the fake `machine` and
`network` of tests/firmware) and reads gc.mem_alloc() around `import main`, which imports everything the
robot loads at power-up:

- allocated: the heap `import main` allocates, nothing collected meanwhile (run.mjs gives the port a 64 MB
  heap), the compiler's garbage of the .py files included: an upper bound on what the import keeps;
- kept: what is still allocated after gc.collect(). Under node this port's gc.collect() frees nothing (a
  dropped 100 KB list stays counted), so kept equals allocated there; it is printed in case a port frees.

    .venv/bin/python benchmarks/firmware.py [--json]

Without node (or with no way to install the port) the sizes are printed and the heap is not, with one line
that says why.
"""

import argparse
import gzip
import json
import sys
import tempfile
from importlib import metadata
from pathlib import Path

from flipwalker.firmware_build import build
from flipwalker.versions import stamped

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "micropython"))
import wasm  # noqa: E402  (tests/micropython: run.mjs and the port beside it)

TOKEN, PASSPHRASE = "benchmark-token-0", "benchmark-pass-0"  # fixed: the same bytes every run
FAKES = ("import fake_machine, fake_network; sys.modules['machine'] = fake_machine; "
         "sys.modules['network'] = fake_network")
PROBE = """
import gc, json
known = set(sys.modules)
gc.collect()
before = gc.mem_alloc()
import main
allocated = gc.mem_alloc() - before
gc.collect()
kept = gc.mem_alloc() - before
print('HEAP ' + json.dumps({'allocated_bytes': allocated, 'kept_bytes': kept, 'version': sys.version,
                            'modules': len([m for m in sys.modules if m not in known])}))
"""


def import_heap(bundle):
    """{'allocated_bytes', 'kept_bytes', 'modules', 'version'} of `import main` from `bundle` inside
    MicroPython; wasm.Missing if node is not there; RuntimeError with MicroPython's last line if it fails."""
    done = wasm.run(["--mount", "%s:/" % bundle, "--mount", "%s:/fakes" % (ROOT / "tests" / "firmware"),
                     "--mount", "%s:/flipwalker/sitl" % (ROOT / "src" / "flipwalker" / "sitl"),  # the fakes' chips
                     "--path", "/fakes", "--setup", FAKES, "--setup", PROBE])
    heaps = [json.loads(line[5:]) for line in done.stdout.splitlines() if line.startswith("HEAP ")]
    if done.returncode != 0 or not heaps:
        said = (done.stderr.strip() or done.stdout.strip() or "no output").splitlines()[-1]
        raise RuntimeError("MicroPython could not import the bundle in %s: %s" % (bundle, said))
    return heaps[-1]


def measure():
    """Both bundles' reports (files, groups, total) and their import heaps (None, with the reason, without
    node)."""
    out = {"mpy_cross": metadata.version("mpy-cross"), "bundles": {}, "heap": {}, "heap_unavailable": None}
    with tempfile.TemporaryDirectory() as scratch:
        for kind, mpy in (("py", False), ("mpy", True)):
            bundle = Path(scratch) / kind
            report = build(bundle, token=TOKEN, password=PASSPHRASE, mpy=mpy)
            out["bundles"][kind] = {key: report[key] for key in ("files", "groups", "total_bytes")}
            if not mpy:
                out["panel_gzip_bytes"] = sum(len(gzip.compress(path.read_bytes(), 9, mtime=0))
                                              for path in sorted((bundle / "panel").iterdir()))
            if out["heap_unavailable"] is None:
                try:
                    out["heap"][kind] = import_heap(bundle)
                except wasm.Missing as missing:
                    out["heap_unavailable"] = str(missing)
    if out["heap_unavailable"]:
        out["heap"] = None
    return out


ROW = "%-32s %10s %12s"


def _n(count):
    return "{:,}".format(count)


def show(figures):
    py, mpy = figures["bundles"]["py"], figures["bundles"]["mpy"]
    print("firmware bundle, shipped bytes per file (mpy-cross %s, -march=xtensawin for --mpy)"
          % figures["mpy_cross"])
    print("%-32s %10s %12s" % ("file (--mpy: as .mpy but main.py)", ".py bundle", "--mpy bundle"))
    for source, compiled in zip(py["files"], mpy["files"]):
        print(ROW % (source["path"], _n(source["shipped_bytes"]), _n(compiled["shipped_bytes"])))
    print(ROW % ("total", _n(py["total_bytes"]), _n(mpy["total_bytes"])))
    for part in sorted(py["groups"]):
        print(ROW % ("  " + part, _n(py["groups"][part]), _n(mpy["groups"][part])))
    print("panel gzipped (each file gzip -9, as a server may send it): %s bytes" % _n(figures["panel_gzip_bytes"]))
    if figures["heap"] is None:
        print("heap at import: not measured: " + figures["heap_unavailable"])
        return
    heap = figures["heap"]
    print("heap at import (`import main`: %d modules; %s under node):"
          % (heap["py"]["modules"], heap["py"]["version"].split("; ")[-1]))
    for kind, label in (("py", ".py"), ("mpy", "--mpy")):
        print("  %-6s %9s bytes allocated (upper bound), %9s still allocated after gc.collect()"
              % (label, _n(heap[kind]["allocated_bytes"]), _n(heap[kind]["kept_bytes"])))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    args = parser.parse_args()
    try:
        figures = measure()
    except RuntimeError as error:
        raise SystemExit("error: %s" % error)
    if args.json:
        print(json.dumps(stamped(figures)))
    else:
        show(figures)


if __name__ == "__main__":
    main()
