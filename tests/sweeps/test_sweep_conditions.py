"""`sweep --spread` and `--calibration`: the points run drawn robots or a profile's mean robot (in the workers
too), keys and folders keep them apart, and a plain sweep's keys are what they were."""

import pytest
from typer.testing import CliRunner

from flipwalker import sweeps
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L
from flipwalker.sim.profile import load


def speeds(folder, **conditions):
    spec = sweeps.Sweep("drive", MODEL_L, {"distance": [0.5]}, (0, 1), **conditions)
    return [r["speed_bl_per_s"] for r in sorted(sweeps.run(spec, folder, workers=2).rows, key=lambda r: r["seed"])]


def test_spread_and_a_profile_reach_the_workers_and_stay_in_their_folders(tmp_path):
    plain = speeds(tmp_path / "plain")
    drawn = speeds(tmp_path / "drawn", spread=True)
    weak = speeds(tmp_path / "weak", profile={"wheel_torque": 0.6})
    assert plain[0] == plain[1] and drawn[0] != drawn[1]  # the mean robot twice; two robots
    assert weak[0] < 0.95 * plain[0]  # the profile's weaker motors, in a spawned worker
    with pytest.raises(sweeps.StoreError, match="rows run under drawn robots around the datasheet robot"):
        speeds(tmp_path / "drawn")
    paper = sweeps.Sweep("drive", MODEL_L, {}, (0,), profile=load("paper")).points()[0]
    assert paper.key != sweeps.Sweep("drive", MODEL_L, {}, (0,)).points()[0].key
    assert "calibration" not in paper.inputs and paper.conditions["calibration"] == load("paper")


def test_a_plain_sweeps_keys_do_not_change():
    """The key of a datasheet point hashes its inputs alone, as before conditions existed (resumes stay)."""
    from flipwalker.sweeps.points import key_of

    point = sweeps.Sweep("drive", MODEL_L, {}, (3,)).points()[0]
    inputs = {k: v for k, v in point.inputs.items() if k != "key"}
    assert point.key == key_of(inputs) and point.conditions is None


def test_sweep_calibration_refuses_a_bad_profile_in_one_line(tmp_path):
    result = CliRunner().invoke(app, ["sweep", "drive", "--calibration", "nowhere"])
    assert result.exit_code == 2 and "no calibration 'nowhere'" in result.output and "Traceback" not in result.output
