"""The twin runner on its own: real time, a camera only while watched, and recovery from a diverged twin."""

import time

import pytest

from flipwalker.server.runner import TwinRunner, check_speed
from polling import wait_for


def test_simulated_time_follows_the_wall_clock(runner):
    wall0, sim0 = time.perf_counter(), runner.sim_time
    time.sleep(1.0)  # the wall-clock second the rate is measured over
    rate = (runner.sim_time - sim0) / (time.perf_counter() - wall0)
    assert 0.7 < rate < 1.1  # never ahead of the clock; behind only on a machine that is very busy


def test_speed_scales_the_clock():
    from flipwalker.design.params import MODEL_S

    fast = TwinRunner.build(MODEL_S, speed=3.0).start()
    try:
        assert wait_for(lambda: fast.sim_time > 0.9, 5)  # under way (0.3 s of wall time at speed 3)
        wall0, sim0 = time.perf_counter(), fast.sim_time
        time.sleep(1.0)  # the wall-clock second the rate is measured over
        rate = (fast.sim_time - sim0) / (time.perf_counter() - wall0)
    finally:
        fast.close()
    assert 2.0 < rate < 3.3


def test_camera_renders_only_while_watched(runner):
    before = runner.frame()[0]
    time.sleep(0.5)  # nothing to wait for: the time in which an unwatched camera must render nothing
    assert runner.frame()[0] == before  # nobody watches: no frames rendered
    runner.watch()
    try:
        assert wait_for(lambda: runner.frame()[0] >= before + 3, 10), runner.camera_error
    finally:
        runner.unwatch()
    time.sleep(0.3)  # the frame in flight at unwatch() lands (nothing tells when; one more is allowed below)
    stopped = runner.frame()[0]
    time.sleep(0.5)  # ...and then none for this long
    assert runner.frame()[0] <= stopped + 1


def test_a_diverged_twin_is_reset_and_the_loop_goes_on(runner):
    start = runner.twin.segment_pose("a")[0]
    with runner.twin.lock:
        runner.twin.data.qvel[:] = 1e6  # what a blown-up simulation looks like
    assert wait_for(lambda: runner.errors > 0, 5)
    assert "simulation reset" in runner.last_error
    assert runner.alive
    sim = runner.sim_time
    assert wait_for(lambda: runner.sim_time > sim + 0.2, 5)
    with runner.twin.lock:
        now = runner.twin.segment_pose("a")[0]
    assert max(abs(p - q) for p, q in zip(now, start)) < 0.01  # back in the initial pose
    assert runner.telemetry()["current"] is None


@pytest.mark.parametrize("speed", [0, -1, 101, float("nan"), True])
def test_speed_must_be_sensible(speed):
    with pytest.raises(ValueError):
        check_speed(speed)
    with pytest.raises(ValueError):
        TwinRunner.build(None, speed=speed)  # refused before any twin is built
