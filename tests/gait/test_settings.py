"""gait/settings.py: the gait's settings named once (DEFAULTS, RANGES), settings_for(design) for the twin and
the firmware bundle alike (CPython only: it reads the Designs and runs the firmware build)."""

import json
import math
import subprocess
import sys

import pytest

from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.gait import sequencer
from flipwalker.gait.settings import DEFAULTS, MAY_BE_OFF, RANGES, settings_for
from flipwalker.firmware_build import firmware_config


def test_every_default_has_a_range_and_lies_inside_it():
    assert set(RANGES) == set(DEFAULTS)
    assert set(MAY_BE_OFF) <= set(DEFAULTS)
    for key, value in DEFAULTS.items():
        low, high = RANGES[key]
        assert (value is None and key in MAY_BE_OFF) or low <= value <= high, (key, value, RANGES[key])
    assert sequencer.DEFAULTS is DEFAULTS  # the Sequencer runs with these, not a copy of its own


@pytest.mark.parametrize("design", [MODEL_L, MODEL_S], ids=["L", "S"])
def test_settings_for_a_design_are_its_geometry_and_in_range(design):
    settings = settings_for(design)
    assert settings == {"leg_limit": design.theta_max, "push_angle": design.theta_max - math.radians(2.0),
                        "pry_angle": -(design.theta_max - math.radians(2.0)),
                        "cycle_advance": 2.0 * design.segment_length}
    for key, value in settings.items():
        low, high = RANGES[key]
        assert low <= value <= high, (key, value)
    config = firmware_config()  # the board takes them as they are
    config["validate"](config["merged"]({"token": "robot-token-42", "gait": settings,
                                         "wifi": {"password": "pass-word-1", "ap_password": "pass-word-2"}}))


def test_model_s_differs_from_l_by_its_segment_not_its_servo():
    small, large = settings_for(MODEL_S), settings_for(MODEL_L)
    assert small["cycle_advance"] == 2.0 * MODEL_S.segment_length < large["cycle_advance"] == 2.0 * MODEL_L.segment_length
    for key in ("leg_limit", "push_angle", "pry_angle"):  # one servo (Table 1's range of motion) in both
        assert small[key] == large[key]


def test_the_firmware_refuses_a_gait_setting_out_of_range_and_lets_landed_quiet_and_the_sweep_be_off():
    config = firmware_config()
    base = {"token": "robot-token-42", "wifi": {"password": "pass-word-1", "ap_password": "pass-word-2"}}
    for gait in ({"landed_quiet": None}, {"leg_rate": None}, {"leg_rate": 2.5}):
        assert config["validate"](config["merged"]({**base, "gait": gait}))["gait"] == gait
    for gait, where in (({"landed_quiet": 9.0}, "gait.landed_quiet"), ({"retries": 1.0}, "gait.retries"),
                        ({"leg_limit": None}, "gait.leg_limit"), ({"leg_rate": 0.05}, "gait.leg_rate")):
        with pytest.raises(ValueError, match=where):
            config["validate"](config["merged"]({**base, "gait": gait}))


def _build(tmp_path, *options):
    out = tmp_path / "bundle"
    done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--out", str(out), "--json",
                           "--token", "robot-token-42", *options], capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout), json.loads((out / "config.json").read_text())


def test_firmware_build_writes_its_models_gait_and_the_config_files_gait_wins(tmp_path):
    wiring = tmp_path / "robot.json"
    wiring.write_text(json.dumps({"gait": {"retries": 2, "cycle_advance": 0.43}}))
    report, config = _build(tmp_path, "--model", "s", "--config", str(wiring))
    assert report["design"] == MODEL_S.name
    assert config["gait"] == {**settings_for(MODEL_S), "retries": 2, "cycle_advance": 0.43}
    report, config = _build(tmp_path)  # Model L without --model
    assert report["design"] == MODEL_L.name and config["gait"] == settings_for(MODEL_L)
    done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--out", str(tmp_path / "x"),
                           "--model", "M"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--model must be S or L" in done.stderr
