"""`flipwalker serve --log DIR --foxglove`: the served twin streams its topics to a Foxglove WebSocket client
on 127.0.0.1 while it runs, and leaves an MCAP file that reads back with every tick, the commands the API
answered and their outcomes, once the server stops."""

import json
import math
import signal
import time

import httpx
import pytest
from mcap_protobuf.decoder import DecoderFactory
from websockets.sync.client import connect

from flipwalker.gait import GAIT_DT
from flipwalker.recording.topics import TOPICS
from flipwalker.server import launch
from foxglove_client import SUBPROTOCOLS, Schema, advertised_until, data, subscribe
from mcap_read import read_mcap

TOKEN = "recording-test-token"


def printed(process, prefix, lines=8):
    """The rest of the first line (of the next `lines`) that `serve` printed starting with `prefix`."""
    for _ in range(lines):
        line = process.stdout.readline()
        if line.startswith(prefix):
            return line[len(prefix):].strip()
    raise AssertionError("serve printed no line starting %r" % prefix)


def test_serve_log_and_foxglove_record_the_served_twin(tmp_path):
    process, url = launch.serve("--token", TOKEN, "--log", str(tmp_path / "logs"), "--foxglove", "--foxglove-port",
                                "0", "--state", str(tmp_path / "state.json"))
    try:
        path = printed(process, "recording to ").split(" (")[0]
        ws_url = printed(process, "Foxglove WebSocket: ")
        assert ws_url.startswith("ws://127.0.0.1:") and ":0/" not in ws_url
        assert "/?token=" + TOKEN + " " in ws_url + " "  # the API's token: nobody else reads the camera
        ws_url = ws_url.split(" (")[0]
        with httpx.Client(base_url=url, headers={"Authorization": "Bearer " + TOKEN}, timeout=10) as client, \
                connect(ws_url, subprotocols=SUBPROTOCOLS, open_timeout=5) as ws:
            advertised = advertised_until(ws, {"/legs", "/commands", "/scene"})
            wanted = {1: "/legs", 2: "/commands"}
            subscribe(ws, advertised, wanted)
            answer = client.post("/api/command", json={"cmd": "leg", "segment": "a", "angle": 30}).json()
            assert answer["status"] in ("running", "done"), answer
            got = {topic: [] for topic in wanted.values()}
            decoder = DecoderFactory().decoder_for("protobuf", Schema(advertised["/commands"]))
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline and not (any("leg: done" in text for text in got["/commands"])
                                                       and len(got["/legs"]) > 10):
                try:
                    frame = data(ws.recv(timeout=0.5))
                except TimeoutError:
                    continue
                if frame is not None:
                    got[wanted[frame[0]]].append(frame[2] if frame[0] == 1 else decoder(frame[2]).message)
            assert "#%d leg segment=a angle=30: running" % answer["id"] in got["/commands"], got["/commands"]
            assert "#%d leg: done" % answer["id"] in got["/commands"], got["/commands"]
            assert len(got["/legs"]) > 10  # one a tick (20 ms) for as long as it is subscribed
            assert answer["lease"] not in json.dumps(got["/commands"])  # the lease is never written down
            assert client.get("/api/twin").json()["recording"] is True
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=20) in (0, 130)
    finally:
        process.kill()
    summary, messages, decoded, _ = read_mcap(path)
    assert sorted(c.topic for c in summary.channels.values()) == TOPICS  # the twin's: scene, tf, camera too
    legs = decoded["/legs"]
    assert len(legs) > 0.3 / GAIT_DT  # from the start to the leg in place: one frame a tick
    times = [m.log_time for _, m in messages["/legs"]]
    assert abs(time.time_ns() - times[-1]) < 120e9  # stamped in wall time, a gait tick apart
    assert all(abs(b - a - GAIT_DT * 1e9) < 1e3 for a, b in zip(times, times[1:]))
    a = [j.position for m in legs for j in m.joints if j.name == "a"]
    assert abs(a[-1] - math.radians(30)) < math.radians(3) and abs(a[0]) < math.radians(3)
    logs = [m.message for m in decoded["/commands"]]
    assert "#%d leg segment=a angle=30: running" % answer["id"] in logs and "#%d leg: done" % answer["id"] in logs
    assert decoded["/camera/onboard"] and decoded["/scene"]


def test_a_busy_foxglove_port_is_a_one_line_error(tmp_path):
    import socket
    import subprocess
    import sys

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        out = subprocess.run([sys.executable, "-m", "flipwalker", "serve", "--port", "0", "--robot",
                              "http://127.0.0.1:9", "--foxglove-port", str(busy.getsockname()[1]),
                              "--log", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "cannot open port" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []  # no empty MCAP left behind


@pytest.mark.parametrize("args, said", [
    (["--foxglove-origin", "https://lichtblick.example.org"], "add --foxglove"),
    (["--foxglove", "--foxglove-origin", "lichtblick.example.org/app"], "scheme://host[:port]"),
])
def test_a_bad_foxglove_origin_is_a_one_line_error(args, said):
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "flipwalker", "serve", "--port", "0", *args],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and said in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
