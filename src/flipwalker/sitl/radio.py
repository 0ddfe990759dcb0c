"""MicroPython's `network` module for one SITL board: the ESP32's station and access-point interfaces.

The Radio is the air around the board: the networks in range with their passwords, and whether links
hold (`up` False drops every station link, as walking out of range does). Joining a network not in range,
or with the wrong password, never connects, as on the board; an access point refuses a WPA2 password
shorter than 8 characters, as the ESP-IDF does. The HTTP server itself listens on the host's own socket.
"""

from flipwalker.sitl import esp32
from flipwalker.sitl.esp32 import AP_IF, STA_IF

AUTH_OPEN, AUTH_WPA2_PSK = 0, 3
STAT_IDLE, STAT_CONNECTING, STAT_GOT_IP, STAT_NO_AP_FOUND = 1000, 1001, 1010, 201
AP_ADDRESS = ("192.168.4.1", "255.255.255.0", "192.168.4.1", "192.168.4.1")
STA_ADDRESS = ("10.0.0.42", "255.255.255.0", "10.0.0.1", "10.0.0.1")


class Radio:
    def __init__(self, networks=None):
        self.networks = dict(networks or {})  # ssid -> password of the networks in range
        self.up = True
        self.interfaces = {}  # STA_IF / AP_IF -> its WLAN, once made


class WLAN(esp32.WLAN):
    radio = None  # set on each board's own subclass

    def __init__(self, interface=STA_IF):
        esp32.WLAN.__init__(self, interface)
        known = self.radio.interfaces.get(interface)  # one radio: a second WLAN object is the same interface
        if known is not None:
            self.on, self.joined, self.settings = known.on, known.joined, known.settings
        self.radio.interfaces[interface] = self

    def connect(self, ssid=None, password=None, bssid=None):
        self._joining()
        found = self.radio.networks.get(ssid, object())
        self.joined = ssid if found == password else None

    def disconnect(self):
        self.joined = None

    def isconnected(self):
        if self.interface == AP_IF:
            return self.on
        return self.joined is not None and self.radio.up

    def status(self, *args):
        if self.interface == AP_IF:
            return STAT_GOT_IP if self.on else STAT_IDLE
        return STAT_GOT_IP if self.isconnected() else STAT_NO_AP_FOUND

    def config(self, *args, **settings):
        if not self.on:
            raise OSError("Wifi Not Started")
        if args:
            return self.settings.get(args[0])
        if settings.get("authmode") == AUTH_WPA2_PSK and len(settings.get("password", "")) < 8:
            raise ValueError("password too short")
        self.settings.update(settings)
        return None

    def ifconfig(self, *args):
        if self.interface == AP_IF:
            return AP_ADDRESS if self.on else ("0.0.0.0",) * 4
        return STA_ADDRESS if self.isconnected() else ("0.0.0.0",) * 4


def module(radio):
    """A fresh `network` module whose interfaces live in `radio`."""
    import types

    m = types.ModuleType("network")
    m.WLAN = type("WLAN", (WLAN,), {"radio": radio})
    m.STA_IF, m.AP_IF, m.AUTH_OPEN, m.AUTH_WPA2_PSK = STA_IF, AP_IF, AUTH_OPEN, AUTH_WPA2_PSK
    m.STAT_IDLE, m.STAT_CONNECTING, m.STAT_GOT_IP, m.STAT_NO_AP_FOUND = (
        STAT_IDLE, STAT_CONNECTING, STAT_GOT_IP, STAT_NO_AP_FOUND)
    return m
