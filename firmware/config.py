"""The robot's settings: defaults for an ESP32 DevKit wiring, overridden by config.json written at build time.

`flipwalker firmware build` writes config.json with the API token and the Wi-Fi settings, plus whatever its
--config file adds (pins for another wiring, say). Units as the parts are specified: GPIO numbers, I2C
addresses, microseconds, ohms.
"""

import json

from flipwalker import protocol

DEFAULTS = {
    "token": "",  # required: every /api/* call must present it
    "wifi": {"mode": "ap", "ssid": "flipwalker", "password": "", "timeout_s": 15},  # mode: ap | sta
    "port": 80,
    "gait_hz": protocol.GAIT_HZ,
    "servos": {"a": {"pin": 13}, "b": {"pin": 14}},  # each may add min_us, max_us, trim_deg, invert
    "motors": {"left": {"pwm": 25, "dir": 26, "dir2": 32}, "right": {"pwm": 27, "dir": 33, "dir2": 4}},
    "wheel_rad_s": 15.7,  # no-load wheel speed at duty 1 (yellow TT gearmotor at 5 V, about 150 rpm)
    "i2c": {"id": 0, "scl": 22, "sda": 21, "freq": 400000},
    "ina226": {"address": 0x40, "shunt_ohms": 0.1, "max_amps": 3.2},
    "imu": {"a": {"address": 0x68}, "b": {"address": 0x69}},  # one MPU-6050 per segment (AD0 high on b)
    "camera_url": "",  # shown by the panel when the board has no camera module, e.g. an ESP32-CAM's stream
    "gait": {},  # Sequencer geometry overrides in SI (rad, s, m), e.g. {"push_angle": 2.2}; {} = Model L
}


def load(path="config.json"):
    """DEFAULTS overridden by the file (one level deep for the dict-valued settings); checks the token."""
    config = {}
    for key in DEFAULTS:
        value = DEFAULTS[key]
        config[key] = dict(value) if isinstance(value, dict) else value
    try:
        with open(path) as f:
            given = json.load(f)
    except OSError:
        given = {}
    for key in given:
        if key not in DEFAULTS:
            raise ValueError("%s: unknown setting '%s'" % (path, key))
        if isinstance(DEFAULTS[key], dict) and isinstance(given[key], dict):
            config[key].update(given[key])
        else:
            config[key] = given[key]
    if not isinstance(config["token"], str) or len(config["token"]) < 8:
        raise ValueError("%s: 'token' must be a string of 8+ characters (flipwalker firmware build sets it)"
                         % path)
    if sorted(config["imu"]) != ["a", "b"]:
        raise ValueError("%s: the gait senses each flip with an IMU per segment: set 'imu' for 'a' and 'b'" % path)
    return config
