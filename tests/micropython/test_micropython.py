"""The firmware and controller tests again, inside a real MicroPython 1.27 (WebAssembly port, under node).

The bundle that `flipwalker firmware build` makes is copied into MicroPython's filesystem as it would be
onto the ESP32 (once as .py, once as the xtensawin .mpy files), with the fake `machine` installed and
microdot's TestClient added; the same test modules as on CPython then run there.
"""

import json
from pathlib import Path

import microdot
import pytest

import wasm
from flipwalker.firmware_build import build
from needs import unavailable

TESTS = Path(__file__).resolve().parent.parent
MODULES = ["test_fw_drivers", "test_fw_routes", "test_controller", "test_maneuvers"]
SETUP = ("import fake_machine, fake_network; sys.modules['machine'] = fake_machine; "
         "sys.modules['network'] = fake_network")


@pytest.mark.parametrize("mpy", [False, True], ids=["py", "mpy"])
def test_firmware_tests_pass_inside_micropython(tmp_path, mpy):
    try:
        wasm.node()
    except wasm.Missing as missing:
        unavailable(str(missing))
    bundle = tmp_path / "bundle"
    build(bundle, token="unused-by-the-tests", mpy=mpy)
    test_client = Path(microdot.__file__).resolve().parent / "test_client.py"
    args = ["--mount", "%s:/" % bundle,
            "--mount", "%s:/lib/microdot/test_client.py" % test_client,
            "--mount", "%s:/tests/firmware" % (TESTS / "firmware"), "--mount", "%s:/tests/gait" % (TESTS / "gait"),
            "--mount", "%s:/flipwalker/sitl" % (TESTS.parent / "src" / "flipwalker" / "sitl"),  # the fakes' chips
            "--path", "/tests/firmware", "--path", "/tests/gait", "--setup", SETUP] + MODULES
    done = wasm.run(args)
    lines = done.stdout.splitlines()
    results = [json.loads(line[7:]) for line in lines if line.startswith("RESULT ")]
    assert results, "no result from MicroPython:\n" + done.stdout[-3000:] + done.stderr[-3000:]
    result = results[-1]
    assert "MicroPython v1.27" in result["version"]
    assert result["failed"] == [], "\n".join(lines[-60:])
    assert done.returncode == 0
    passed = [line[5:] for line in lines if line.startswith("PASS ")]
    assert result["passed"] == len(passed) >= 35, result
    for module in MODULES:  # every module really ran there
        assert any(name.startswith(module + ".") for name in passed), module
