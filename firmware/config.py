"""The robot's settings: defaults for an ESP32 DevKit wiring, overridden by config.json written at build time.

`flipwalker firmware build` writes config.json with the API token and the Wi-Fi settings, plus whatever its
--config file adds (pins for another wiring, say). Units as the parts are specified: GPIO numbers, I2C
addresses, microseconds, ohms.

validate() checks every field's type and range, once, for both places that must refuse a bad config:
the build (so it never reaches the board) and the boot (a file edited or corrupted on the board). It
raises ValueError with one line naming the field, what it must be, and what it is.
"""

import json

from flipwalker import protocol
from flipwalker.gait.settings import DEFAULTS as GAIT_DEFAULTS, MAY_BE_OFF as GAIT_MAY_BE_OFF, RANGES as GAIT_RANGES

SHUNT_FULL_SCALE_V = 0.08192  # the INA226's shunt input range, V

DEFAULTS = {
    "token": "",  # required: every /api/* call must present it
    # mode: ap (the robot opens WPA2 network `ssid` with `password`) | sta (it joins `ssid`); if joining fails
    # it opens `ssid_fallback` with `ap_password`. The build generates the passwords it is not given.
    "wifi": {"mode": "ap", "ssid": "flipwalker", "password": "", "timeout_s": 15, "ap_password": ""},
    "port": 80,
    "gait_hz": protocol.GAIT_HZ,
    "servos": {"a": {"pin": 13}, "b": {"pin": 14}},  # each may add min_us, max_us, trim_deg, invert
    "motors": {"left": {"pwm": 25, "dir": 26, "dir2": 32}, "right": {"pwm": 27, "dir": 33, "dir2": 4}},
    "wheel_rad_s": 17.45,  # no-load wheel speed at duty 1, rad/s: the twin's TT motor (sim.power.tt_motor: 200
    # rpm at 6 V on the 5 V rail, 167 rpm); tests/sim/test_sensing.py holds the two equal
    "i2c": {"id": 0, "scl": 22, "sda": 21, "freq": 400000},
    "ina226": {"address": 0x40, "shunt_ohms": 0.01, "max_amps": 6.0},  # a 10 mOhm shunt: full scale 8.2 A
    # (81.92 mV); the cell draws 3.8 A as the wheels start. The common module's 0.1 ohm reads at most 0.82 A
    "imu": {"a": {"address": 0x68}, "b": {"address": 0x69}},  # one MPU-6050 per segment (AD0 high on b)
    "camera_url": "",  # shown by the panel when the board has no camera module, e.g. an ESP32-CAM's stream
    "gait": {},  # Sequencer settings over gait.settings.DEFAULTS in SI (rad, s, m), e.g. {"push_angle": 2.2}; the
    # build writes its --model's (gait.settings.settings_for), then --config's "gait" over them
    "hosts": [],  # host names to serve besides IP addresses and localhost (e.g. "flipwalker.local")
}

FALLBACK_SSID = "flipwalker"
GPIOS = tuple(range(0, 20)) + (21, 22, 23, 25, 26, 27, 32, 33, 34, 35, 36, 37, 38, 39)
OUTPUTS = tuple(p for p in GPIOS if p < 34 and p not in (6, 7, 8, 9, 10, 11))  # 6-11: the SPI flash


class _Bad(ValueError):
    pass


def _shown(value):
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _fail(where, what, value):
    raise _Bad("'%s' must be %s, got %s" % (where, what, _shown(value)))


def _int(where, value, low, high):
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        _fail(where, "a whole number in %d..%d" % (low, high), value)


def _num(where, value, low, high):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value or not low <= value <= high:
        _fail(where, "a number in %g..%g" % (low, high), value)


def _text(where, value, low, high, secret=False):
    if not isinstance(value, str) or not low <= len(value) <= high:
        if secret:  # never echo a password, even a wrong one
            raise _Bad("'%s' must be text of %d to %d characters" % (where, low, high))
        _fail(where, "text of %d to %d characters" % (low, high), value)


def _flag(where, value):
    if not isinstance(value, bool):
        _fail(where, "true or false", value)


def _fields(where, value, known, required=()):
    """Check `value` is an object with only `known` keys and every `required` one."""
    if not isinstance(value, dict):
        _fail(where, "an object", value)
    for key in value:
        if key not in known:
            raise _Bad("'%s' has no setting '%s'; it has: %s" % (where, key, ", ".join(sorted(known))))
    for key in required:
        if key not in value:
            raise _Bad("'%s' needs '%s'" % (where, key))


def _pin(where, value, pins):
    if value not in OUTPUTS or isinstance(value, bool):
        _fail(where, "an output GPIO of the ESP32 (%s)" % ", ".join(str(p) for p in OUTPUTS), value)
    if value in pins:
        raise _Bad("'%s': GPIO%d is already '%s'" % (where, value, pins[value]))
    pins[value] = where


def _wifi(w):
    _fields("wifi", w, ("mode", "ssid", "password", "timeout_s", "ap_password"),
            ("mode", "ssid", "password", "timeout_s", "ap_password"))
    if w["mode"] not in ("ap", "sta"):
        _fail("wifi.mode", "'ap' (the robot opens a network) or 'sta' (it joins one)", w["mode"])
    _text("wifi.ssid", w["ssid"], 1, 32)
    if w["mode"] == "ap" and not w["password"]:
        raise _Bad("'wifi.password' is empty: the access point is WPA2 only (flipwalker firmware build makes one)")
    _text("wifi.password", w["password"], 8, 63, True)
    _int("wifi.timeout_s", w["timeout_s"], 1, 120)
    _text("wifi.ap_password", w["ap_password"], 8, 63, True)


def _servos(servos, pins):
    _fields("servos", servos, ("a", "b"), ("a", "b"))
    for s in ("a", "b"):
        where = "servos." + s
        servo = servos[s]
        _fields(where, servo, ("pin", "min_us", "max_us", "span_deg", "limit_deg", "trim_deg", "invert",
                               "speed_dps", "freq"), ("pin",))
        _pin(where + ".pin", servo["pin"], pins)
        for key, low, high in (("min_us", 300, 1500), ("max_us", 1500, 2700), ("freq", 40, 330)):
            if key in servo:
                _int(where + "." + key, servo[key], low, high)
        for key, low, high in (("span_deg", 90, 360), ("limit_deg", 10, 180), ("trim_deg", -45, 45),
                               ("speed_dps", 10, 3000)):
            if key in servo:
                _num(where + "." + key, servo[key], low, high)
        if "invert" in servo:
            _flag(where + ".invert", servo["invert"])


def _motors(motors, pins):
    _fields("motors", motors, ("left", "right"), ("left", "right"))
    for side in ("left", "right"):
        where = "motors." + side
        motor = motors[side]
        _fields(where, motor, ("pwm", "dir", "dir2", "freq", "invert"), ("pwm", "dir"))
        _pin(where + ".pwm", motor["pwm"], pins)
        _pin(where + ".dir", motor["dir"], pins)
        if motor.get("dir2") is not None:
            _pin(where + ".dir2", motor["dir2"], pins)
        if "freq" in motor:
            _int(where + ".freq", motor["freq"], 100, 40000)
        if "invert" in motor:
            _flag(where + ".invert", motor["invert"])


def _buses(config, pins):
    bus = config["i2c"]
    _fields("i2c", bus, ("id", "scl", "sda", "freq"), ("id", "scl", "sda", "freq"))
    _int("i2c.id", bus["id"], 0, 1)
    _pin("i2c.scl", bus["scl"], pins)
    _pin("i2c.sda", bus["sda"], pins)
    _int("i2c.freq", bus["freq"], 10000, 1000000)
    ina = config["ina226"]
    _fields("ina226", ina, ("address", "shunt_ohms", "max_amps"), ("address",))
    _int("ina226.address", ina["address"], 0x40, 0x4F)
    _num("ina226.shunt_ohms", ina["shunt_ohms"], 0.0005, 10.0)
    _num("ina226.max_amps", ina["max_amps"], 0.01, 80.0)
    if ina["max_amps"] > SHUNT_FULL_SCALE_V / ina["shunt_ohms"]:  # the chip would clip every larger current
        raise _Bad("'ina226': a %g ohm shunt reads at most %.2f A (the INA226's 81.92 mV), less than max_amps %g:"
                   " a larger current reads as that (a 0.01 ohm shunt reads up to 8.2 A)"
                   % (ina["shunt_ohms"], SHUNT_FULL_SCALE_V / ina["shunt_ohms"], ina["max_amps"]))
    imus = config["imu"]
    _fields("imu", imus, ("a", "b"), ("a", "b"))  # the gait senses each flip with an IMU per segment
    for s in ("a", "b"):
        _fields("imu." + s, imus[s], ("address", "axes"), ("address",))
        if imus[s]["address"] not in (0x68, 0x69) or isinstance(imus[s]["address"], bool):
            _fail("imu.%s.address" % s, "0x68 (104) or 0x69 (105), an MPU-6050's", imus[s]["address"])
        axes = imus[s].get("axes", [1, 2, 3])
        if not isinstance(axes, (list, tuple)) or sorted(abs(a) if isinstance(a, int) else 0 for a in axes) != [1, 2, 3]:
            _fail("imu.%s.axes" % s, "the chip axes 1, 2, 3 in segment order, each signed, e.g. [1, -2, -3]", axes)
    if imus["a"]["address"] == imus["b"]["address"]:
        raise _Bad("'imu': both MPU-6050s at address %d: set AD0 high on one (0x69)" % imus["a"]["address"])


def _rest(config):
    token = config["token"]
    if not isinstance(token, str) or not 8 <= len(token) <= 64 or " " in token or '"' in token or "'" in token:
        raise _Bad("'token' must be a string of 8 to 64 characters without spaces or quotes "
                   "(flipwalker firmware build sets it)")
    _int("port", config["port"], 1, 65535)
    _int("gait_hz", config["gait_hz"], 10, 200)  # the deadman and the flips need the loop to run
    _num("wheel_rad_s", config["wheel_rad_s"], 0.1, 200.0)
    url = config["camera_url"]
    _text("camera_url", url, 0, 200)
    if url and not (url.startswith("http://") or url.startswith("https://")):
        _fail("camera_url", "empty or an http:// or https:// URL", url)
    gait = config["gait"]
    _fields("gait", gait, GAIT_RANGES)
    for key in gait:
        if gait[key] is None and key in GAIT_MAY_BE_OFF:
            continue
        low, high = GAIT_RANGES[key]
        whole = isinstance(GAIT_DEFAULTS[key], int)
        (_int if whole else _num)("gait." + key, gait[key], low, high)
    hosts = config["hosts"]
    if not isinstance(hosts, list) or len(hosts) > 8:
        _fail("hosts", "a list of at most 8 host names", hosts)
    for name in hosts:
        _text("hosts[]", name, 1, 253)


def validate(config, where="config.json"):
    """Check a whole settings dict (DEFAULTS' keys, each merged); ValueError 'WHERE: field ...' if anything
    is off. Returns `config`."""
    try:
        _fields("settings", config, DEFAULTS, DEFAULTS)
        pins = {}
        _wifi(config["wifi"])
        _servos(config["servos"], pins)
        _motors(config["motors"], pins)
        _buses(config, pins)
        _rest(config)
    except _Bad as error:
        raise ValueError("%s: %s" % (where, error))
    return config


def usable(part, value):
    """Whether `value` passes the check of one part ('wifi' or 'motors') on its own (recovery uses it)."""
    try:
        (_wifi if part == "wifi" else _motors)(*((value,) if part == "wifi" else (value, {})))
        return True
    except (_Bad, KeyError, TypeError, AttributeError):
        return False


def merged(given, where="config.json"):
    """DEFAULTS overridden by `given` (one level deep for the dict-valued settings); ValueError on an unknown
    setting or a value of the wrong kind."""
    if not isinstance(given, dict):
        raise ValueError("%s: must hold a JSON object of settings" % where)
    config = {}
    for key in DEFAULTS:
        value = DEFAULTS[key]
        config[key] = dict(value) if isinstance(value, dict) else value
    for key in given:
        if key not in DEFAULTS:
            raise ValueError("%s: unknown setting '%s'; known: %s" % (where, key, ", ".join(sorted(DEFAULTS))))
        if isinstance(DEFAULTS[key], dict):
            if not isinstance(given[key], dict):
                raise ValueError("%s: '%s' must be an object, got %s" % (where, key, _shown(given[key])))
            config[key].update(given[key])
        else:
            config[key] = given[key]
    return config


def load(path="config.json"):
    """The settings in `path` merged over DEFAULTS and validated; ValueError (one line) if the file is
    unreadable, not JSON, or any setting is off."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as error:
        raise ValueError("%s: cannot be read (%s): copy the bundle from flipwalker firmware build" % (path, error))
    try:
        given = json.loads(text)
    except ValueError as error:
        raise ValueError("%s: not JSON (%s)" % (path, error))
    return validate(merged(given, path), path)
