"""A fake of MicroPython's `network` module (ESP32 Wi-Fi), installed as `network` only by the tests: SITL's
(flipwalker.sitl.radio) over one radio the tests set.

`reachable` names the networks in range with their passwords; joining any other never connects, as on
the board. Like the ESP32, an access point refuses a WPA2 password shorter than 8 characters.
"""

from flipwalker.sitl import radio
from flipwalker.sitl.radio import AP_IF, AUTH_OPEN, AUTH_WPA2_PSK, STA_IF  # noqa: F401

_air = radio.Radio()
reachable = _air.networks  # ssid -> password of the networks in range
interfaces = _air.interfaces  # STA_IF / AP_IF -> the WLAN object, for the tests to inspect


class WLAN(radio.WLAN):
    radio = _air
