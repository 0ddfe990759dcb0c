"""`flipwalker firmware build` and the mpy-cross check (CPython only: it runs the compiler and the CLI)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from flipwalker import firmware_build
from flipwalker.design.params import MODEL_L
from flipwalker.firmware_build import ARCH, BuildError, build, compile_mpy
from flipwalker.gait.settings import settings_for

SRC = Path(firmware_build.__file__).resolve().parent


def test_protocol_gate_and_gait_compile_for_the_esp32(tmp_path):
    sources = [SRC / "protocol.py", SRC / "gate.py"] + sorted((SRC / "gait").glob("*.py"))
    assert {p.name for p in sources} >= {"protocol.py", "gate.py", "body.py", "controller.py", "lease.py", "store.py",
                                         "sequencer.py"}
    for source in sources:
        target = tmp_path / (source.stem + ".mpy")
        size = compile_mpy(source, target, ARCH)
        assert size == target.stat().st_size > 0
        assert target.read_bytes()[:2] == b"M\x06"  # a MicroPython .mpy, format version 6


def test_a_file_that_does_not_compile_is_named_with_the_compilers_reason(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f(:\n    pass\n")
    with pytest.raises(BuildError, match=r"bad\.py does not compile for xtensawin: .*SyntaxError"):
        compile_mpy(bad, tmp_path / "bad.mpy")


def test_build_writes_the_whole_bundle_with_sizes_and_config(tmp_path):
    out = tmp_path / "bundle"
    done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--out", str(out), "--json",
                           "--token", "robot-token-42", "--wifi", "sta", "--ssid", "lab", "--password", "secret-pass"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    shipped = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert shipped == {entry["path"] for entry in report["files"]}
    assert {"main.py", "app.py", "body.py", "config.json", "drivers/servo.py", "drivers/ina226.py",
            "flipwalker/protocol.py", "flipwalker/gate.py", "flipwalker/gait/controller.py",
            "flipwalker/gait/lease.py", "flipwalker/gait/store.py", "flipwalker/gait/sequencer.py",
            "lib/microdot/microdot.py", "lib/microdot/sse.py", "panel/index.html"} <= shipped
    assert not any("test_client" in path for path in shipped)
    assert report["total_bytes"] == sum((out / path).stat().st_size for path in shipped)
    assert all(e["mpy_bytes"] for e in report["files"] if e["path"].endswith(".py"))
    config = json.loads((out / "config.json").read_text())
    fallback = config["wifi"].pop("ap_password")
    assert config["token"] == "robot-token-42" and config["wifi"] == {"mode": "sta", "ssid": "lab",
                                                                      "password": "secret-pass"}
    assert len(fallback) >= 16 and report["ap_password"] == fallback  # the AP it opens if the join fails
    assert not report["token_generated"] and report["wifi_password"] is None


def test_a_settings_file_reaches_config_json_and_unknown_settings_are_refused(tmp_path):
    wiring = tmp_path / "robot.json"
    wiring.write_text(json.dumps({"servos": {"a": {"pin": 18}, "b": {"pin": 19}}, "gait": {"retries": 2}}))
    build(tmp_path / "bundle", token="robot-token-42", settings=firmware_build.robot_settings(wiring))
    config = json.loads((tmp_path / "bundle" / "config.json").read_text())
    assert config["servos"]["a"] == {"pin": 18} and config["gait"] == {**settings_for(MODEL_L), "retries": 2}
    assert config["token"] == "robot-token-42"
    wiring.write_text(json.dumps({"servo": {}}))
    with pytest.raises(BuildError, match="unknown setting.*servo"):
        firmware_build.robot_settings(wiring)
    wiring.write_text("{not json")
    with pytest.raises(BuildError, match="robot.json"):
        firmware_build.robot_settings(wiring)


def test_mpy_bundle_ships_compiled_modules_but_keeps_main_py(tmp_path):
    report = build(tmp_path / "mpy", token="robot-token-42", mpy=True)
    paths = {e["path"] for e in report["files"]}
    assert "main.py" in paths and "app.mpy" in paths and "flipwalker/gait/sequencer.mpy" in paths
    assert not any(p.endswith(".py") and p != "main.py" for p in paths)
    source = build(tmp_path / "py", token="robot-token-42")
    assert report["total_bytes"] < source["total_bytes"]


def test_mpy_builds_from_two_checkouts_in_different_folders_are_byte_identical(tmp_path):
    # src/ and firmware/ copied to two folders, each built by the CLI from its own copy with the same token
    # and passphrase (config.json holds them; without them it differs by design): every shipped file has the
    # same bytes, and none names a folder of either checkout or of the installed microdot
    repo, skip = firmware_build.FIRMWARE.parent, shutil.ignore_patterns("__pycache__")
    built = []
    for name in ("one", "another-checkout"):
        root = tmp_path / name
        for part in ("src", "firmware"):
            shutil.copytree(repo / part, root / part, ignore=skip)
        env = dict(os.environ, PYTHONPATH=str(root / "src"))
        where = subprocess.run([sys.executable, "-c", "import flipwalker.firmware_build as b; print(b.FIRMWARE)"],
                               env=env, cwd=root, capture_output=True, text=True, timeout=60)
        assert where.stdout.strip() == str(root / "firmware"), where  # this copy is what gets built
        out = root / "bundle"
        done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--mpy", "--out", str(out),
                               "--token", "robot-token-42", "--password", "fixed-pass-123", "--json"],
                              env=env, cwd=root, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        built.append({p.relative_to(out).as_posix(): p.read_bytes() for p in out.rglob("*") if p.is_file()})
        for path, data in built[-1].items():
            assert str(tmp_path).encode() not in data and b"site-packages" not in data, path
    first, second = built
    assert sorted(first) == sorted(second) and sum(p.endswith(".mpy") for p in first) >= 20
    assert [p for p in sorted(first) if first[p] != second[p]] == []


def test_the_default_access_point_is_wpa2_with_a_generated_passphrase_printed_beside_the_token(tmp_path):
    out = tmp_path / "bundle"
    done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    wifi = json.loads((out / "config.json").read_text())["wifi"]
    assert wifi["mode"] == "ap" and len(wifi["password"]) >= 16 and wifi["ap_password"] == wifi["password"]
    lines = done.stdout.splitlines()
    token_line = next(k for k, line in enumerate(lines) if "API token" in line)
    assert "WPA2" in lines[token_line + 1] and wifi["password"] in lines[token_line + 1]
    again = build(tmp_path / "again")
    assert again["wifi_password"] != wifi["password"]  # a fresh one each build


@pytest.mark.parametrize("settings,message", [
    ({"gait_hz": 0}, r"'gait_hz' must be a whole number in 10\.\.200, got 0"),
    ({"gait_hz": "50"}, "'gait_hz' must be a whole number"),
    ({"port": 70000}, "'port'"),
    ({"servos": {"a": {"pin": 34}}}, r"'servos\.a\.pin' must be an output GPIO"),
    ({"servos": {"a": {"pin": 25}}}, "GPIO25 is already"),
    ({"servos": {"a": {"pin": 13, "min_us": -5}}}, "min_us"),
    ({"motors": {"left": {"pwm": 25}}}, "'motors.left' needs 'dir'"),
    ({"i2c": {"freq": 0}}, "i2c.freq"),
    ({"imu": {"a": {"address": 0x69}}}, "both MPU-6050s"),
    ({"imu": {"a": {"address": 0x68, "axes": [1, 1, 3]}}}, "imu.a.axes"),
    ({"gait": {"push_angle": 99}}, "gait.push_angle"),
    ({"gait": {"jump": 1}}, "'gait' has no setting 'jump'"),
    ({"wheel_rad_s": float("nan")}, "wheel_rad_s"),
    ({"hosts": ["x" * 300]}, "hosts"),
    ({"hosts": "robot.local"}, "hosts"),
    ({"ina226": {"shunt_ohms": 0}}, "shunt_ohms"),
    ({"ina226": {"shunt_ohms": 0.1}}, r"a 0\.1 ohm shunt reads at most 0\.82 A .*less than max_amps 6"),  # clips
])
def test_a_bad_config_is_refused_at_build_time_with_one_clear_line(tmp_path, settings, message):
    wiring = tmp_path / "robot.json"
    wiring.write_text(json.dumps(settings))
    with pytest.raises(BuildError, match=message):
        build(tmp_path / "never", token="robot-token-42", settings=firmware_build.robot_settings(wiring))
    assert not (tmp_path / "never").exists()
    done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--out", str(tmp_path / "cli"),
                           "--config", str(wiring)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr


def test_build_refuses_bad_settings_and_a_broken_module_without_writing(tmp_path, monkeypatch):
    for kwargs, message in (({"password": "short"}, "8 to 63"), ({"wifi_mode": "mesh"}, "wifi.mode"),
                            ({"wifi_mode": "sta", "password": ""}, "wifi.password"), ({"token": "abc"}, "token"),
                            ({"ssid": "x" * 33}, "wifi.ssid"), ({"camera_url": "ftp://cam"}, "camera_url")):
        with pytest.raises(BuildError, match=message):
            build(tmp_path / "never", **kwargs)
    assert not (tmp_path / "never").exists()
    broken = tmp_path / "firmware"
    shutil.copytree(firmware_build.FIRMWARE, broken)
    (broken / "drivers" / "servo.py").write_text("def set(angle:\n")
    monkeypatch.setattr(firmware_build, "FIRMWARE", broken)
    with pytest.raises(BuildError, match=r"1 file\(s\) do not compile: .*servo\.py"):
        build(tmp_path / "never")
    assert not (tmp_path / "never").exists()


def test_cli_reports_errors_in_one_line_with_exit_code_2(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    done = subprocess.run([sys.executable, "-m", "flipwalker", "firmware", "build", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.startswith("error: ") and done.stderr.count("\n") == 1
    assert "Traceback" not in done.stderr and (tmp_path / "notes.txt").read_text() == "mine"


def test_only_the_control_loop_feeds_the_watchdog():
    import ast

    feeds = []
    for path in sorted(firmware_build.FIRMWARE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        for function in ast.walk(tree):
            if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(function):
                    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "feed":
                        feeds.append((path.name, function.name))
    assert feeds == [("main.py", "control_loop")], feeds


def test_a_rebuild_into_an_older_bundle_keeps_its_token_unless_asked_for_a_new_one(tmp_path):
    out = tmp_path / "bundle"
    first = build(out)
    assert first["token_generated"] and not first["token_kept"]
    again = build(out)  # the robot and its users know the first token: a rebuild must not change it silently
    assert again["token"] == first["token"] and again["token_kept"] and not again["token_generated"]
    assert json.loads((out / "config.json").read_text())["token"] == first["token"]
    fresh = build(out, new_token=True)
    assert fresh["token"] != first["token"] and fresh["token_generated"]
    given = build(out, token="chosen-token-123")
    assert given["token"] == "chosen-token-123" and not given["token_kept"]
