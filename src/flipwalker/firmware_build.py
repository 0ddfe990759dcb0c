"""`flipwalker firmware build`: the folder to copy onto the ESP32, every module checked by mpy-cross.

The bundle mirrors the board's filesystem: firmware/ at the root (main.py runs at boot), the shared
`flipwalker/protocol.py`, `flipwalker/gate.py` and `flipwalker/gait/`, microdot under lib/, the panel under
panel/, and a config.json with the API token and the Wi-Fi settings. Each .py is compiled with
`mpy-cross -march=xtensawin` (the ESP32's Xtensa LX6/LX7) so a file MicroPython cannot load fails here,
not on the robot; with mpy=True the compiled .mpy files are shipped instead (less RAM at import).

A build is byte-reproducible: each .mpy carries its path in the bundle (mpy-cross -s), not the checkout's,
and the files come in a fixed order, so two checkouts anywhere give the same bytes for the same sources,
token and passphrases (config.json holds those, generated afresh unless given).
"""

import json
import secrets
import shutil
import subprocess
import tempfile
from pathlib import Path

import flipwalker
from flipwalker.gait.settings import settings_for

PACKAGE = Path(flipwalker.__file__).resolve().parent
FIRMWARE = PACKAGE.parent.parent / "firmware"  # a source checkout: src/flipwalker -> repo/firmware
MICRODOT_MODULES = ("__init__.py", "microdot.py", "helpers.py", "sse.py")  # what the app imports
ARCH = "xtensawin"
KEEP_SOURCE = ("main.py", "boot.py")  # MicroPython runs these by name, as .py
SHARED = ("__init__.py", "protocol.py", "gate.py")  # flipwalker's floor-1 modules the robot runs (and gait/)


class BuildError(Exception):
    """The bundle cannot be made; the message says which file or setting and why."""


def sources():
    """[(path in the bundle, source file)] for every file the robot needs, in a stable order."""
    if not (FIRMWARE / "main.py").is_file():
        raise BuildError("firmware sources not found at %s (build from a source checkout)" % FIRMWARE)
    try:
        import microdot
    except ImportError:
        raise BuildError("microdot is not installed: pip install 'flipwalker[firmware]'") from None
    files = [(str(p.relative_to(FIRMWARE)), p) for p in sorted(FIRMWARE.rglob("*.py"))
             if "__pycache__" not in p.parts]
    files += [("flipwalker/" + name, PACKAGE / name) for name in SHARED]
    files += [("flipwalker/gait/" + p.name, p) for p in sorted((PACKAGE / "gait").glob("*.py"))]
    microdot_dir = Path(microdot.__file__).resolve().parent
    files += [("lib/microdot/" + name, microdot_dir / name) for name in MICRODOT_MODULES]
    files += [("panel/" + p.name, p) for p in sorted((PACKAGE / "panel").iterdir())
              if p.is_file() and not p.name.startswith(".")]
    return files


def compile_mpy(source, target, arch=ARCH, name=None):
    """Compile `source` to `target` with mpy-cross for `arch`; BuildError with the compiler's message.

    name: the file name the .mpy carries for tracebacks (mpy-cross -s), e.g. its path in the bundle;
    without it mpy-cross embeds `source` as given, and the bytes depend on where the checkout lies."""
    try:
        import mpy_cross
    except ImportError:
        raise BuildError("mpy-cross is not installed: pip install 'flipwalker[firmware]'") from None
    named = ("-s", name) if name else ()
    process = mpy_cross.run("-march=" + arch, *named, "-o", str(target), str(source),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stdout, stderr = process.communicate()
    if process.returncode != 0:
        message = (stderr or stdout).strip().splitlines()
        raise BuildError("%s does not compile for %s: %s" % (source, arch, message[-1] if message else "?"))
    return target.stat().st_size


def firmware_config():
    """firmware/config.py as a namespace (its DEFAULTS, merged and validate), the very code the board runs."""
    import runpy

    return runpy.run_path(str(FIRMWARE / "config.py"))


def robot_settings(path):
    """The settings in the JSON file `path` (wiring, IMU addresses, gait), checked against firmware/config.py."""
    known = firmware_config()["DEFAULTS"]
    try:
        settings = json.loads(Path(path).read_text())
    except (OSError, ValueError) as error:
        raise BuildError("--config %s: %s" % (path, error)) from None
    if not isinstance(settings, dict):
        raise BuildError("--config %s: must hold a JSON object of settings" % path)
    unknown = sorted(set(settings) - set(known))
    if unknown:
        raise BuildError("--config %s: unknown setting(s) %s; known: %s" % (path, ", ".join(unknown), ", ".join(known)))
    return settings


def bundle_config(token, wifi_mode, ssid, password, camera_url, settings, design):
    """(config.json's dict, Wi-Fi passphrase generated or None), checked in full by firmware/config.py's own
    validate: a config the board would refuse at boot is refused here, with the same one-line message.

    Its "gait" is gait.settings.settings_for(design), as the twin runs that design, with the "gait" of
    `settings` over it.

    The access point is WPA2 only: without --password a passphrase is generated, and in mode 'sta' one more
    (wifi.ap_password) for the access point the robot opens when it cannot join."""
    module = firmware_config()
    ap_password = secrets.token_urlsafe(12)
    generated = None
    if wifi_mode == "ap" and not password:
        password = generated = ap_password
    config = dict(settings or {})
    gait = config.get("gait", {})  # not an object: merged says so, in the board's words
    config["gait"] = {**settings_for(design), **gait} if isinstance(gait, dict) else gait
    wifi = dict(config.get("wifi") or {})
    wifi.update({"mode": wifi_mode, "ssid": ssid, "password": password,
                 "ap_password": password if wifi_mode == "ap" else ap_password})
    config.update({"token": token, "wifi": wifi, "camera_url": camera_url})
    try:
        module["validate"](module["merged"](config, "config.json"), "config.json")
    except ValueError as error:
        raise BuildError(str(error)) from None
    return config, generated


def kept_token(out):
    """The token of the bundle already in `out` (a rebuild keeps it: the robot and its users know it), or None."""
    try:
        token = json.loads((Path(out) / "config.json").read_text()).get("token")
    except (OSError, ValueError, AttributeError):
        return None
    return token if isinstance(token, str) and len(token) >= 8 else None


def build(out, token=None, wifi_mode="ap", ssid="flipwalker", password="", camera_url="", mpy=False,
          settings=None, new_token=False, design=None):
    """Write the bundle to `out`; return a report dict with every file's size in bytes and the token.

    Without `token` a rebuild into an older bundle keeps its token (new_token: a fresh one).
    settings: more config.json entries (a robot_settings() dict), e.g. pins; the options above win.
    design: the robot the gait is for (a design.params.Design; None: Model L), its settings_for in "gait"."""
    kept = None if token is not None or new_token else kept_token(out)
    generated = token is None and kept is None
    token = kept or (secrets.token_urlsafe(16) if generated else token)
    if design is None:
        from flipwalker.design.params import MODEL_L as design
    config, wifi_generated = bundle_config(token, wifi_mode, ssid, password, camera_url, settings, design)
    out = Path(out)
    if out.exists() and any(out.iterdir()) and not (out / "main.py").is_file():
        raise BuildError("%s is not empty and is not a firmware bundle; choose another --out" % out)
    files, errors = [], []
    with tempfile.TemporaryDirectory() as scratch:
        for k, (dest, source) in enumerate(sources()):
            entry = {"path": dest, "bytes": source.stat().st_size, "mpy_bytes": None}
            if dest.endswith(".py"):
                compiled = Path(scratch) / ("%d.mpy" % k)
                try:
                    entry["mpy_bytes"] = compile_mpy(source, compiled, name=dest)
                except BuildError as error:
                    errors.append(str(error))
                entry["compiled"] = compiled
            files.append((entry, source))
        if errors:
            raise BuildError("%d file(s) do not compile: %s" % (len(errors), "; ".join(errors)))
        if out.exists():
            shutil.rmtree(out)
        for entry, source in files:
            compiled = entry.pop("compiled", None)
            ship_mpy = mpy and compiled is not None and entry["path"] not in KEEP_SOURCE
            if ship_mpy:
                entry["path"] = entry["path"][:-3] + ".mpy"
            target = out / entry["path"]
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(compiled if ship_mpy else source, target)
            entry["shipped_bytes"] = target.stat().st_size
    (out / "config.json").write_text(json.dumps(config, indent=1) + "\n")
    entries = [entry for entry, _ in files]
    entries.append({"path": "config.json", "bytes": (out / "config.json").stat().st_size, "mpy_bytes": None,
                    "shipped_bytes": (out / "config.json").stat().st_size})
    groups = {}
    for entry in entries:
        part = entry["path"].split("/")[0] if "/" in entry["path"] else "firmware"
        part = {"lib": "microdot", "drivers": "firmware"}.get(part, part)
        groups[part] = groups.get(part, 0) + entry["shipped_bytes"]
    return {"out": str(out), "arch": ARCH, "mpy": mpy, "files": entries, "groups": groups,
            "total_bytes": sum(e["shipped_bytes"] for e in entries), "token": token, "token_generated": generated,
            "token_kept": kept is not None, "design": design.name,
            "ssid": ssid, "wifi_password": wifi_generated, "ap_password": config["wifi"]["ap_password"]}
