"""Boot: read config.json, build the body, join or open the Wi-Fi, run the gait loop and the HTTP API.

MicroPython runs this file at power-up. `boot()` is the part without radio, so the tests can run it.

Failing safe:
- config.json is validated in full (config.validate, as at build time); a bad one, or hardware that does
  not answer, boots into recovery: wheels at 0, nothing else driven, and an HTTP server that says what is
  wrong on every route (503), reachable on the configured network or, without one, the open access point
  'flipwalker-recovery' (it serves that message only: no token, no motion).
- A hardware watchdog (machine.WDT) is fed by the control loop and nothing else: a loop that hangs (an I2C
  read that never returns) resets the board within WDT_MS. The board then boots as at power-up (legs folded
  wherever it lies), but status says why: machine.reset_cause() WDT_RESET becomes last_error (mode 'error')
  until a `clear`.
- Every loop exception and every way out of main() puts the wheels at 0 and the servos on hold
  (RobotBody.safe); a loop exception also latches the e-stop and says why in status.
- The station network is rejoined with backoff when it drops; a failed join at boot opens the WPA2
  access point 'flipwalker' (wifi.ap_password) and keeps trying the station.
- The e-stop and the command ids are kept in state.json on the flash across reboots.
"""

import asyncio
import json

import clock
import config
from app import create_app, create_recovery_app
from body import from_config
from drivers.camera import open_camera
from flipwalker.gait.controller import Controller
from flipwalker.gait.store import FileStore
from flipwalker.gait.sequencer import Sequencer

WDT_MS = 2000  # the control loop must feed the watchdog at least this often, or the board resets
STATE_FILE = "state.json"
RECOVERY_SSID = "flipwalker-recovery"
BACKOFF_S = (1, 60)  # first and longest wait between tries to rejoin the station network
RESET_CAUSES = ("PWRON_RESET", "HARD_RESET", "WDT_RESET", "DEEPSLEEP_RESET", "SOFT_RESET")  # machine's names
WATCHDOG_RESET = ("the watchdog reset the board (machine.reset_cause() WDT_RESET): its control loop hung for "
                  "%g s, maybe mid-flip, and the legs were folded at boot wherever it lay; look at it, then clear"
                  % (WDT_MS / 1000))


def build(settings, panel_dir="panel", state=None):
    """(app, controller) over the hardware that `settings` describes (checked again here: a settings dict
    may come from elsewhere than config.load). state: the file for the e-stop and the ids, or None."""
    config.validate(settings, "settings")
    body = from_config(settings)
    try:
        for segment in ("a", "b"):  # fold the legs: the servos give no feedback, so start from a known angle
            body.set_leg(segment, 0.0)
        store = FileStore(state) if state else None
        controller = Controller(body, Sequencer(body, settings["gait"] or None), store=store)
        app = create_app(controller, settings["token"], panel_dir, open_camera(), settings["camera_url"],
                         names=settings["hosts"])
    except BaseException:
        body.safe()
        raise
    return app, controller


def boot(path="config.json", panel_dir="panel", state=STATE_FILE):
    """('run', app, controller, settings) or, when the config or the hardware fails, ('recovery', app, reason,
    wifi settings or None), with the wheels at 0 either way."""
    try:
        settings = config.load(path)
        app, controller = build(settings, panel_dir, state)
        after_reset(controller, reset_cause())
        return "run", app, controller, settings
    except Exception as error:  # ValueError from the config, OSError from a part that does not answer
        reason = str(error) if isinstance(error, ValueError) else "hardware: %s: %s" % (type(error).__name__, error)
        safe_pins(path)
        return "recovery", create_recovery_app(reason), reason, usable_wifi(path)


def reset_cause():
    """Why the board last started, by the name the machine module gives it ('WDT_RESET', ...)."""
    import machine

    cause = machine.reset_cause()
    for name in RESET_CAUSES:
        if getattr(machine, name, None) == cause:
            return name
    return "unknown (%r)" % (cause,)


def after_reset(controller, cause):
    """Say on the serial console why the board started; a watchdog's reset also in status (last_error): a
    hung loop is a fault, though the board that comes back is idle and folded like one just powered up."""
    print("boot: reset cause %s" % cause)
    if cause == "WDT_RESET":
        controller.last_error = WATCHDOG_RESET


def _given(path):
    """The file's settings merged over the defaults, unchecked; None if there is no such JSON object."""
    try:
        with open(path) as f:
            return config.merged(json.loads(f.read()))
    except Exception:
        return None


def safe_pins(path):
    """Wheels at 0 without a body: the motor pins of the file's wiring if it names them sensibly, else the
    default wiring's, driven low (PWM duty 0, direction pins 0). Never raises."""
    from drivers.motor import Motor

    given = _given(path)
    motors = given["motors"] if given is not None and config.usable("motors", given["motors"]) \
        else config.DEFAULTS["motors"]
    for side in ("left", "right"):
        try:
            Motor(**motors[side])
        except Exception as error:
            print("recovery: could not drive motor %s low: %s" % (side, error))


def usable_wifi(path):
    """The file's Wi-Fi settings if they pass config's check, else None (recovery opens its own network)."""
    given = _given(path)
    return given["wifi"] if given is not None and config.usable("wifi", given["wifi"]) else None


def fault(controller, text):
    """A fault in the loop: wheels 0 and servos on hold first (straight at the PWM), then latch the e-stop
    and say why in status."""
    controller.body.safe()
    try:
        controller.submit({"cmd": "estop"})
    except Exception as error:
        text += "; e-stop: %s" % (error,)
    controller.last_error = "%s (emergency stop latched: wheels 0, servos holding)" % text


async def control_loop(controller, hz, wdt=None):
    """controller.tick() at `hz`, keeping the period however long a tick takes, feeding `wdt` each turn.

    The loop must outlive any fault, or the deadman dies with it and the wheels keep their last duty:
    an exception is a fault() and the loop goes on. It is the only place the watchdog is fed, so a loop
    that stops (or hangs inside a tick) resets the board."""
    period = 1000 // hz
    while True:
        start = clock.ticks_ms()
        try:
            controller.tick()
        except Exception as error:
            fault(controller, "control loop: %s: %s" % (type(error).__name__, error))
        if wdt is not None:
            wdt.feed()
        await asyncio.sleep(max(0, period - clock.ticks_diff(clock.ticks_ms(), start)) / 1000)


class WifiKeeper:
    """Rejoins the station network when it drops: tries after BACKOFF_S[0] s, then waits twice as long
    after each failed try, up to BACKOFF_S[1] s; a success starts the wait again from the first."""

    def __init__(self, station, ssid, password):
        self.station, self.ssid, self.password = station, ssid, password
        self.wait_s = BACKOFF_S[0]
        self.next_ms = None  # when to try next, once the link is seen down
        self.tries = 0

    def poll(self, now_ms):
        """Look at the link at `now_ms`; True if it tried to join now."""
        if self.station.isconnected():
            self.wait_s, self.next_ms = BACKOFF_S[0], None
            return False
        if self.next_ms is None:
            self.next_ms = now_ms + self.wait_s * 1000
            return False
        if clock.ticks_diff(now_ms, self.next_ms) < 0:
            return False
        self.tries += 1
        try:
            self.station.connect(self.ssid, self.password)
        except OSError as error:  # the radio is busy with the last try: the next one comes later
            print("wifi: rejoining %r: %s" % (self.ssid, error))
        self.wait_s = min(BACKOFF_S[1], self.wait_s * 2)
        self.next_ms = now_ms + self.wait_s * 1000
        return True


async def keep_wifi(keeper, period_s=0.5):
    while True:
        keeper.poll(clock.ticks_ms())
        await asyncio.sleep(period_s)


def open_ap(ssid, password):
    """A WPA2 access point `ssid` (an open one only without a password: recovery, nothing to drive)."""
    import network

    ap = network.WLAN(network.AP_IF)
    ap.active(True)
    if password:
        ap.config(essid=ssid, password=password, authmode=network.AUTH_WPA2_PSK)
    else:
        ap.config(essid=ssid, authmode=network.AUTH_OPEN)
    return ap.ifconfig()[0]


def connect(wifi):
    """Join the configured network (mode 'sta'), else open the WPA2 access point; (IP address, WifiKeeper or
    None). A failed join opens the fallback access point and leaves the keeper trying the station."""
    import network

    ssid, password = wifi["ssid"], wifi["password"]
    if wifi["mode"] != "sta":
        return open_ap(ssid, password), None
    station = network.WLAN(network.STA_IF)
    station.active(True)
    station.connect(ssid, password)
    keeper = WifiKeeper(station, ssid, password)
    for _ in range(wifi["timeout_s"] * 10):
        if station.isconnected():
            return station.ifconfig()[0], keeper
        clock.sleep_ms(100)
    print("could not join %r; opening the WPA2 access point %r (wifi.ap_password) and trying again in the "
          "background" % (ssid, config.FALLBACK_SSID))
    return open_ap(config.FALLBACK_SSID, wifi["ap_password"]), keeper


async def serve(app, controller, settings, keeper=None, wdt=None):
    asyncio.create_task(control_loop(controller, settings["gait_hz"], wdt))
    if keeper is not None:
        asyncio.create_task(keep_wifi(keeper))
    await app.start_server(port=settings["port"])


def watchdog():
    from machine import WDT

    return WDT(timeout=WDT_MS)


def run(app, controller, settings):
    """Connect, start the watchdog, serve until the server ends; whatever ends it, wheels 0, servos hold."""
    try:
        address, keeper = connect(settings["wifi"])
        print("flipwalker panel at http://%s:%d/" % (address, settings["port"]))
        asyncio.run(serve(app, controller, settings, keeper, watchdog()))
    finally:
        controller.body.safe()
        print("flipwalker stopped: wheels at 0, servos holding")


def recover(app, reason, wifi):
    print("RECOVERY MODE (nothing moves): " + reason)
    try:
        if wifi is not None and wifi["mode"] == "sta":
            address, _ = connect(wifi)
        elif wifi is not None:
            address = open_ap(wifi["ssid"], wifi["password"])
        else:
            address = open_ap(RECOVERY_SSID, "")
        print("recovery: the reason is served at http://%s/" % address)
    except Exception as error:  # no radio either: the serial console has the reason
        print("recovery: no network: %s" % (error,))
        return
    asyncio.run(app.start_server(port=80))


def main():
    mode, app, detail, settings = boot()
    if mode == "run":
        run(app, detail, settings)
    else:
        recover(app, detail, settings)


if __name__ == "__main__":
    main()
