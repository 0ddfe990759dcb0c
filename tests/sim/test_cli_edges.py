"""Rough edges of `flipwalker run flat` a new user hits: each answered properly."""

import os
import signal
import subprocess
import sys
import time

import imageio.v3 as iio
import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from mcap_read import read_mcap

runner = CliRunner()


def test_a_negative_seed_is_one_line_not_a_numpy_traceback():
    for command in (["run", "flat"], ["run", "cot"]):
        result = runner.invoke(app, [*command, "--seed", "-1"])
        assert result.exit_code == 2 and "--seed" in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output


def test_driving_prints_no_flip_rows():
    drive = runner.invoke(app, ["run", "flat", "--mode", "drive", "--distance", "100"])
    assert drive.exit_code == 0, drive.output
    assert "distance_m" in drive.output and "speed_bl_per_s" in drive.output
    for row in ("flips_ok", "flips_failed", "advance_per_cycle_m"):
        assert row not in drive.output
    walk = runner.invoke(app, ["run", "flat", "--cycles", "1"])
    assert "flips_ok" in walk.output and "advance_per_cycle_m" in walk.output


def test_video_on_a_headless_machine_without_mujoco_gl(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY",
                                                             "WAYLAND_DISPLAY")}
    out = tmp_path / "walk.mp4"
    done = subprocess.run([sys.executable, "-m", "flipwalker", "run", "flat", "--mode", "drive", "--distance", "60",
                           "--video", str(out), "--json"], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr[-2000:]
    frames = list(iio.imiter(out))
    assert len(frames) >= 5 and frames[0].shape == (480, 640, 3) and frames[-1].std() > 1.0


def _ctrl_c_as_a_terminal():
    """SIGINT back to its default in the child: a shell's background job (`pytest &`) starts with SIGINT
    ignored, every child inherits that, and Python then installs no KeyboardInterrupt at all."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("command, started", [
    (["run", "flat", "--cycles", "100", "--log", "run.mcap"], "run.mcap"),  # the recorder opens in the command
    (["report", "--quick", "--html", "page"], "page"),  # the command makes the folder before its runs
])
def test_ctrl_c_exits_130_with_one_line_and_closes_what_it_opened(tmp_path, command, started):
    process = subprocess.Popen([sys.executable, "-m", "flipwalker", *command], cwd=tmp_path, text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=_ctrl_c_as_a_terminal)
    deadline = time.monotonic() + 60
    while not (tmp_path / started).exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # into its runs
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=30)
    assert process.returncode == 130 and err.strip() == "interrupted", (process.returncode, err[-2000:])
    if started.endswith(".mcap"):  # the recorder was closed on the way out: a complete file (its summary
        # and what it held: how many ticks came before the signal depends on the machine's load)
        summary, _, _, metadata = read_mcap(tmp_path / started)
        assert summary is not None and "versions" in metadata
