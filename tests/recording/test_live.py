"""The live Foxglove WebSocket server on 127.0.0.1: a client connects with the Foxglove subprotocol, sees
every topic advertised, subscribes and receives the twin's messages as it walks."""

import json
import time

import pytest
from mcap_protobuf.decoder import DecoderFactory
from websockets.sync.client import connect

from flipwalker import experiments
from flipwalker.design.params import MODEL_L
from flipwalker.recording import Recorder
from flipwalker.recording.live import LiveServer
from flipwalker.recording.topics import TOPICS
from foxglove_client import SUBPROTOCOLS, Schema, advertised_until, control, data, subscribe


@pytest.fixture
def server():
    live = LiveServer(port=0)
    yield live
    live.close()


def test_a_client_subscribes_and_receives_the_walk(server):
    assert server.port > 0 and server.url == f"ws://127.0.0.1:{server.port}/?token={server.token}"
    recorder = Recorder([server], camera_hz=0)
    run = experiments.Run(MODEL_L, seed=0, recorder=recorder)
    run.start({"cmd": "step", "direction": "forward"})
    with connect(server.url, subprotocols=SUBPROTOCOLS, open_timeout=5) as ws:
        assert ws.subprotocol in SUBPROTOCOLS
        assert "name" in control(ws, "serverInfo")
        advertised = advertised_until(ws, set(TOPICS) - {"/scene", "/tf", "/camera/onboard"})
        run.tick()  # the twin's first frame brings its ground-truth topics
        advertised_until(ws, {"/scene", "/tf"}, advertised)
        assert advertised["/imu/a"]["schemaName"] == "flipwalker.Imu"
        assert advertised["/scene"]["schemaName"] == "foxglove.SceneUpdate"
        wanted = {1: "/imu/a", 2: "/scene", 3: "/commands"}
        subscribe(ws, advertised, wanted)
        got = {topic: [] for topic in wanted.values()}
        deadline = time.monotonic() + 10.0
        while min(len(v) for v in got.values()) < 3 and time.monotonic() < deadline:
            run.tick()  # the subscription takes effect within a few ticks; stepping never waits on it
            if not run.sequencer.busy:
                run.start({"cmd": "step", "direction": "forward"})
            try:
                while True:
                    frame = data(ws.recv(timeout=0.002))
                    if frame is not None:
                        got[wanted[frame[0]]].append(frame[1:])
            except TimeoutError:
                pass
    assert min(len(v) for v in got.values()) >= 3, {k: len(v) for k, v in got.items()}
    times = [t for t, _ in got["/imu/a"]]
    assert times == sorted(times) and len(set(times)) == len(times)
    imu = json.loads(got["/imu/a"][-1][1])
    assert set(imu) == {"acc", "gyro"} and abs(imu["acc"]["z"]) < 200
    schema = advertised["/scene"]
    decoder = DecoderFactory().decoder_for("protobuf", Schema(schema))
    scene = decoder(got["/scene"][-1][1])
    assert sorted(e.id for e in scene.entities) == ["robot a", "robot a_legs", "robot b", "robot b_legs"]
    assert all(e.frame_locked for e in scene.entities) and scene.entities[0].cubes[0].size.x > MODEL_L.width


def test_a_bad_port_is_refused_in_one_sentence():
    with pytest.raises(ValueError, match="0..65535"):
        LiveServer(port=70000)
