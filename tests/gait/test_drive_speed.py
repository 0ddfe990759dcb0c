"""The gait's drive_speed is the robot's own: `flipwalker run drive_level` measures it, and a profile that names
it (sim.profile.GAIT) makes the odometry's reckoning of a drive, which has no wheel encoders, the robot's."""

import pytest

from flipwalker.design.params import MODEL_L
from flipwalker.experiments.drive import drive_level, run_drive
from flipwalker.experiments.harness import Conditions, under
from flipwalker.gait.settings import DEFAULTS
from flipwalker.sim.profile import DATASHEET

SLOW = {**DATASHEET, "wheel_speed": 0.8}  # TT motors at the sellers' lowest 160 rpm


def reckoned(profile) -> float:
    """A 1 m drive on `profile`'s mean robot: the odometry's x over the twin's true advance."""
    runs = []

    def keep(run):
        runs[:] = runs or [(run, run.twin.centroid()[0])]

    with under(Conditions(profile=profile)):
        assert run_drive(MODEL_L, 1.0, watch=keep).outcome == "done"
    run, x0 = runs[0]
    return run.sequencer.odometry.pose()["x"] / (run.twin.centroid()[0] - x0)


def test_slower_motors_are_reckoned_true_once_the_profile_names_their_measured_speed():
    with under(Conditions(profile=SLOW)):
        _, speed, outcome = drive_level(MODEL_L)
    assert outcome == "done" and speed < 0.9 * DEFAULTS["drive_speed"]
    assert reckoned(SLOW) > 1.1  # the datasheet's 0.28 m/s: the odometry runs ahead of the robot
    assert reckoned({**SLOW, "drive_speed": speed}) == pytest.approx(1.0, abs=0.03)


def test_run_drive_level_prints_the_speed_beside_the_level():
    from typer.testing import CliRunner

    from flipwalker.cli import app

    out = CliRunner().invoke(app, ["run", "--nominal", "--calibration", "datasheet", "drive_level"])
    assert out.exit_code == 0, out.output
    line = out.output.strip()
    assert line.startswith("drive_level, L, seed 0: a drive's running current over its starting peak: 0.5")
    speed = float(line.split("its speed ")[1].split(" m/s")[0])
    assert speed == pytest.approx(DEFAULTS["drive_speed"], rel=0.05) and line.endswith("(done)")
