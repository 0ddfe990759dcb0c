"""Benchmark of the main job: `flipwalker serve` over the twin, measured from outside on loopback.

Prints the command round-trip latency (p50/p99) of POST /api/command and GET /api/status, the camera
frames per second a /stream client receives, and the twin's real-time factor (simulated s per wall s),
first with no one watching the camera and then while the stream runs and commands are sent.

    .venv/bin/python benchmarks/serve.py [--seconds 10] [--requests 300] [--model L] [--json]
"""

import argparse
import json
import os
import statistics
import threading
import time

import httpx

from flipwalker.server import launch
from flipwalker.versions import stamped

TOKEN = "benchmark-token"


def cpu_seconds(pid):
    """User + system CPU time of process `pid` so far (Linux /proc), or None elsewhere."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def twin_clock(client):
    state = client.get("/api/twin").json()
    return time.perf_counter(), state["sim_time"]


def real_time_factor(client, seconds):
    wall0, sim0 = twin_clock(client)
    time.sleep(seconds)
    wall1, sim1 = twin_clock(client)
    return (sim1 - sim0) / (wall1 - wall0)


class StreamCounter(threading.Thread):
    """Reads /stream like a browser <img> and counts the JPEG frames that arrive."""

    def __init__(self, url):
        super().__init__(daemon=True)
        self.url, self.times, self.done = url, [], threading.Event()

    def run(self):
        with httpx.stream("GET", self.url + "stream", params={"token": TOKEN}, timeout=30) as response:
            for chunk in response.iter_raw():
                self.times.extend([time.perf_counter()] * chunk.count(b"Content-Type: image/jpeg"))
                if self.done.is_set():
                    return

    def fps(self, since):
        times = [t for t in self.times if t >= since]
        return (len(times) - 1) / (times[-1] - times[0]) if len(times) > 1 else 0.0


def round_trip(client, method, path, body):
    """Milliseconds from sending the request to having read the whole answer."""
    started = time.perf_counter()
    response = client.request(method, path, json=body)
    elapsed = (time.perf_counter() - started) * 1e3
    if response.status_code >= 500:
        raise SystemExit("server error on %s %s: %s" % (method, path, response.text))
    return elapsed


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q / 100.0 * (len(values) - 1))))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each measured phase, s")
    parser.add_argument("--requests", type=int, default=300, help="round trips of each kind")
    parser.add_argument("--model", default="L", choices=["S", "L"])
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    args = parser.parse_args()

    try:
        process, url = launch.serve("--token", TOKEN, "--model", args.model)
    except launch.LaunchError as e:
        raise SystemExit(str(e))
    try:
        with httpx.Client(base_url=url, headers={"Authorization": "Bearer " + TOKEN}, timeout=10) as client:
            time.sleep(1.0)
            cpu0, wall = cpu_seconds(process.pid), time.perf_counter()
            idle_rtf = real_time_factor(client, args.seconds / 2)
            idle_cpu = cpu_seconds(process.pid)
            idle_cpu = idle_cpu and (idle_cpu - cpu0) / (time.perf_counter() - wall)
            stream = StreamCounter(url)
            stream.start()
            time.sleep(1.0)  # the camera thread wakes up and renders its first frames
            since = time.perf_counter()
            cpu0 = cpu_seconds(process.pid)
            wall0, sim0 = twin_clock(client)
            kinds = (("stop", "POST", "/api/command", {"cmd": "stop"}),
                     ("drive", "POST", "/api/command", {"cmd": "drive", "left": 0.0, "right": 0.0, "duration": 0.2}),
                     ("status", "GET", "/api/status", None))
            results = {name: [] for name, _, _, _ in kinds}
            for _ in range(args.requests):  # back to back, interleaved: far busier than a panel
                for name, method, path, body in kinds:
                    results[name].append(round_trip(client, method, path, body))
            remaining = args.seconds - (time.perf_counter() - since)
            if remaining > 0:
                time.sleep(remaining)
            wall1, sim1 = twin_clock(client)
            busy_cpu = cpu_seconds(process.pid)
            busy_cpu = busy_cpu and (busy_cpu - cpu0) / (time.perf_counter() - since)
            fps = stream.fps(since)
            stream.done.set()
            loaded_rtf = (sim1 - sim0) / (wall1 - wall0)
    finally:
        process.terminate()
        process.wait(timeout=10)

    figures = {
        "cpus": os.cpu_count(),
        "model": args.model,
        "real_time_factor_idle": round(idle_rtf, 3),
        "real_time_factor_streaming": round(loaded_rtf, 3),
        "camera_fps": round(fps, 1),
        "camera_fps_required": 15.0,
        "server_cpu_idle": idle_cpu and round(idle_cpu, 3),
        "server_cpu_streaming": busy_cpu and round(busy_cpu, 3),
    }
    for name, values in results.items():
        figures["%s_ms_p50" % name] = round(statistics.median(values), 2)
        figures["%s_ms_p99" % name] = round(percentile(values, 99), 2)
    if args.json:
        print(json.dumps(stamped(figures)))
        return
    print("flipwalker serve benchmark (model %s, %d CPUs, loopback)" % (args.model, figures["cpus"]))
    for name in results:
        print("  %-28s p50 %7.2f ms   p99 %7.2f ms   (%d requests)" % (
            "round trip " + name, figures[name + "_ms_p50"], figures[name + "_ms_p99"], len(results[name])))
    print("  %-28s %7.1f fps (20 asked, 15 required: ratio %.2f)" % ("camera stream", fps, fps / 15.0))
    print("  %-28s %7.3f alone, %.3f while streaming and commanding (ratio %.2f)" % (
        "twin real-time factor", idle_rtf, loaded_rtf, loaded_rtf / idle_rtf if idle_rtf else 0.0))
    if idle_cpu is not None:
        print("  %-28s %7.0f %% of one core alone, %.0f %% while streaming and commanding" % (
            "server process CPU", 100 * idle_cpu, 100 * busy_cpu))


if __name__ == "__main__":
    main()
