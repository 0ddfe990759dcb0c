// Run test modules inside a real MicroPython (the WebAssembly port, v1.27) under node.
//
//   node run.mjs --mount SRC:DEST [--mount ...] [--path DIR ...] [--setup PY] [--pipe OUT,IN] MODULE ...
//
// --mount copies a file or folder of the host into MicroPython's in-memory filesystem (DEST absolute),
// --path puts a folder on sys.path, --setup runs Python before the tests (e.g. install a fake module).
// Every callable named test_* in each MODULE runs; an `async def` test is awaited. One line per test
// ("PASS mod.test" / "FAIL mod.test" + traceback), then "RESULT {json}". Exit status 1 if any failed.
// With --setup and no MODULE only the setup runs (benchmarks/firmware.py measures the heap that way);
// an exception in it is a failure too.
// --pipe OUT,IN gives MicroPython `js.board(text)`: text goes out as one line on fd OUT and the call blocks
// until a line comes back on fd IN, which it returns (the twin's process on the other end: pipe_board.py).

import fs from "node:fs";
import path from "node:path";
import { loadMicroPython } from "@micropython/micropython-webassembly-pyscript";

const mounts = [], paths = [], setups = [], modules = [], pipe = {};
const argv = process.argv.slice(2);
for (let k = 0; k < argv.length; k++) {
  const flag = argv[k];
  if (flag === "--mount") mounts.push(argv[++k]);
  else if (flag === "--path") paths.push(argv[++k]);
  else if (flag === "--setup") setups.push(argv[++k]);
  else if (flag === "--pipe") [pipe.out, pipe.in] = argv[++k].split(",").map(Number);
  else modules.push(flag);
}
if (!modules.length && !setups.length) {
  console.error("usage: node run.mjs --mount SRC:DEST ... [--path DIR] [--setup PY] MODULE ...");
  process.exit(2);
}

function ask(text) {
  fs.writeSync(pipe.out, text + "\n");
  const chunks = [], chunk = Buffer.alloc(65536);
  for (;;) {
    const n = fs.readSync(pipe.in, chunk, 0, chunk.length, null);
    if (n === 0) throw new Error("the board's end of the pipe closed");
    chunks.push(Buffer.from(chunk.subarray(0, n)));
    if (chunk[n - 1] === 10) return Buffer.concat(chunks).toString().slice(0, -1);
  }
}

if (pipe.out !== undefined) globalThis.board = ask;
let result = null;
const mp = await loadMicroPython({
  heapsize: 64 * 1024 * 1024,
  pystack: 64 * 1024,
  stdout: (line) => {
    if (line.startsWith("RESULT ")) result = JSON.parse(line.slice(7));
    console.log(line);
  },
  stderr: (line) => console.error(line),
});

function mkdirs(dir) {
  let at = "";
  for (const part of dir.split("/").filter(Boolean)) {
    at += "/" + part;
    try { mp.FS.mkdir(at); } catch (e) { /* exists */ }
  }
}

function copy(src, dest) {
  if (fs.statSync(src).isDirectory()) {
    mkdirs(dest);
    for (const name of fs.readdirSync(src)) {
      if (name === "__pycache__" || name === "node_modules") continue;
      copy(path.join(src, name), dest + "/" + name);
    }
  } else {
    mkdirs(path.posix.dirname(dest));
    mp.FS.writeFile(dest, fs.readFileSync(src));
  }
}

for (const mount of mounts) {
  const cut = mount.lastIndexOf(":");
  copy(mount.slice(0, cut), mount.slice(cut + 1));
}

const py = JSON.stringify;
await mp.runPythonAsync(`
import sys
for folder in ${py(paths)}:
    sys.path.insert(0, folder)
for line in ${py(setups)}:
    exec(line)
passed, failed = [], []
for name in ${py(modules)}:
    try:
        module = __import__(name)
    except Exception as error:
        print("FAIL " + name + " (import)")
        sys.print_exception(error)
        failed.append(name)
        continue
    for attr in sorted(dir(module)):
        test = getattr(module, attr)
        if not attr.startswith("test_") or not callable(test):
            continue
        label = name + "." + attr
        try:
            result = test()
            if result is not None and hasattr(result, "send"):
                await result
        except Exception as error:
            print("FAIL " + label)
            sys.print_exception(error)
            failed.append(label)
        else:
            print("PASS " + label)
            passed.append(label)
import json
print("RESULT " + json.dumps({"passed": len(passed), "failed": failed, "version": sys.version}))
`);
process.exit(result && result.failed.length === 0 ? 0 : 1);
