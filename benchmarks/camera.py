"""Onboard camera speed on a machine without a GPU: 320 x 240 frames per second on each Mesa backend.

Each backend (MUJOCO_GL=egl over libegl-mesa0, MUJOCO_GL=osmesa over libosmesa6) runs in its own process,
since MuJoCo picks its GL library at import. Prints ms per frame (best of the repeats) and frames per
second, for the camera alone (no physics stepping between frames), pinned to one core.

    .venv/bin/python benchmarks/camera.py [--frames 60] [--repeats 5] [--json]
"""

import argparse
import json
import os
import subprocess
import sys

from flipwalker.versions import stamped

RENDER = """
import json, os, sys, time
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
from flipwalker.sim import Twin
frames, repeats = int(sys.argv[1]), int(sys.argv[2])
twin = Twin()
twin.camera_frame()  # the GL context is made on the first frame
times = []
for _ in range(repeats):
    t0 = time.perf_counter()
    for _ in range(frames):
        twin.camera_frame()
    times.append((time.perf_counter() - t0) / frames)
twin.close_cameras()
print(json.dumps({"ms_per_frame": 1e3 * min(times)}))
"""


def measure(backend, frames, repeats):
    """ms per frame on `backend`, or the reason it could not render."""
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    done = subprocess.run([sys.executable, "-c", RENDER, str(frames), str(repeats)], env=env,
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        return {"error": (done.stderr.strip().splitlines() or ["exit %d" % done.returncode])[-1]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    results = {backend: measure(backend, args.frames, args.repeats) for backend in ("egl", "osmesa")}
    if args.json:
        print(json.dumps(stamped(results)))
        return
    print("onboard camera, 320 x 240, no shadows or reflections, one core, best of %d x %d frames"
          % (args.repeats, args.frames))
    for backend, result in results.items():
        if "error" in result:
            print("  %-7s cannot render: %s" % (backend, result["error"]))
        else:
            ms = result["ms_per_frame"]
            print("  %-7s %5.1f ms a frame, %5.1f frames/s (issue: about 24 frames/s)" % (backend, ms, 1e3 / ms))


if __name__ == "__main__":
    main()
