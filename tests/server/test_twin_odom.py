"""GET /api/twin's odom_start and true_odom over a real server: where the odometry began, from the twin's
truth then (the pair's middle, a's heading), and the pair's true middle in that frame, which the panel's
path plot draws beside the odometry; after a step the truth is where the odometry says, near enough."""

import math

import pytest

from live_server import final_record


def middle(state):
    return [0.5 * (state["segments"]["a"]["pos"][k] + state["segments"]["b"]["pos"][k]) for k in range(3)]


def heading(quat):
    w, x, y, z = quat
    return math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))


def test_the_truth_in_the_odometrys_frame_starts_at_its_origin_and_follows_a_step(client):
    state = client.get("/api/twin").json()
    start = state["odom_start"]
    assert math.dist(start["pos"], middle(state)) < 1e-3  # reset just now: the robot is where it began
    assert start["yaw"] == pytest.approx(heading(state["segments"]["a"]["quat"]), abs=1e-3)
    assert math.hypot(state["true_odom"]["x"], state["true_odom"]["y"]) < 1e-3
    answer = client.command({"cmd": "step", "direction": "forward"})
    assert final_record(client, answer.json()["id"], 20)["status"] == "done"
    state, odom = client.get("/api/twin").json(), client.get("/api/status").json()["odom"]
    true = state["true_odom"]
    assert state["odom_start"] == start  # the same odometry: the same origin
    assert true["x"] > 0.1 and abs(true["y"]) < 0.02  # a flip carried the pair's middle forward
    assert math.hypot(true["x"] - odom["x"], true["y"] - odom["y"]) < 0.03
    c, s = math.cos(start["yaw"]), math.sin(start["yaw"])  # and it is the middle now, seen from the origin
    dx, dy = (m - o for m, o in zip(middle(state)[:2], start["pos"][:2]))
    assert (true["x"], true["y"]) == pytest.approx((c * dx + s * dy, c * dy - s * dx), abs=1e-9)
    assert client.post("/api/twin/reset").status_code == 200  # a new odometry: back at its origin
    assert math.hypot(*client.get("/api/twin").json()["true_odom"].values()) < 1e-3
