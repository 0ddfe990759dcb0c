"""The control lease: one driver at a time, and only while it shows signs of life.

A motion command or `clear` sent while no lease is live takes a new one, whose ID only its taker learns;
while it lives, those commands must carry that ID. Every accepted command carrying it is a sign of life:
a motion goes on only while the last one is at most DEADMAN_S old, and the lease ends after LEASE_IDLE_S
without one, or when released (protocol.DEADMAN_S, protocol.LEASE_IDLE_S). The controller decides what
stops; this module keeps the lease and answers who may command. MicroPython-safe (see body.py).
"""

from flipwalker.gate import same

LEASE_CHARS = "abcdefghijkmnpqrstuvwxyz23456789"  # 32 symbols, no look-alikes: 5 bits each
LEASE_ID_CHARS = 20  # 100 bits
TAG_CHARS = 4  # the public part of a lease ID that telemetry shows (the panel knows its own lease by it)
LEASE_COMMANDS = ("keepalive", "release")  # commands about the lease itself: they need a live one


def _random_bytes(n):
    """n random bytes: os.urandom where there is one (CPython, the ESP32's hardware RNG)."""
    try:
        import os

        return os.urandom(n)
    except (ImportError, AttributeError, NotImplementedError):
        import random  # MicroPython ports without os.urandom: seeded from the hardware where it has one

        return bytes(random.getrandbits(8) for _ in range(n))


def new_lease_id(random_bytes=_random_bytes):
    return "".join(LEASE_CHARS[b & 31] for b in random_bytes(LEASE_ID_CHARS))


class Lease:
    """The live lease ({'id', 'holder', 'seen'} in `live`, or None) on `clock` (seconds)."""

    def __init__(self, clock, deadman_s, idle_s, new_id=new_lease_id):
        self.clock = clock
        self.deadman_s, self.idle_s = deadman_s, idle_s
        self._new_id = new_id
        self.live = None

    def holds(self, lease):
        """Whether `lease` (an ID a command carried) is the live lease's ID, compared in constant time."""
        return self.live is not None and same(lease, self.live["id"])

    def refusal(self, name, lease, holder):
        """Why command `name` carrying `lease` (or None) may not have the lease, or None; when it may, a
        sign of life (and `holder`, when given, is who holds it now)."""
        now = self.clock()
        live = self.live
        if live is None:
            if lease is not None:
                return ("lease %s... has ended (released, idle %.0f s, or a restart): send the command without "
                        "'lease' to take a new one" % (lease[:TAG_CHARS], self.idle_s))
            if name in LEASE_COMMANDS:
                return "no lease is live: a motion command or 'clear' takes one"
            return None
        if lease is None or not self.holds(lease):
            return ("lease held by %s (tag %s, idle %.1f s): send its 'lease', or wait until it is released or "
                    "idle for %.0f s" % (live["holder"] or "another client", live["id"][:TAG_CHARS],
                                         now - live["seen"], self.idle_s))
        live["seen"] = now
        if holder is not None:
            live["holder"] = holder
        return None

    def take(self, holder):
        """A new lease for `holder` (none may be live); returns its ID."""
        self.live = {"id": self._new_id(), "holder": holder, "seen": self.clock()}
        return self.live["id"]

    def seen(self, lease):
        """A sign of life from a command that needs no lease but carries `lease`: counted if it is the live one."""
        if lease is not None and self.holds(lease):
            self.live["seen"] = self.clock()

    def release(self):
        self.live = None

    def expire(self):
        """End a lease idle for idle_s."""
        if self.live is not None and self.clock() - self.live["seen"] > self.idle_s:
            self.live = None

    def alive(self, lease_id):
        """Whether the lease `lease_id` (a motion's) lives and has shown a sign of life within deadman_s."""
        live = self.live
        return live is not None and live["id"] == lease_id and self.clock() - live["seen"] <= self.deadman_s

    def view(self):
        """The lease for telemetry (protocol.TELEMETRY_FIELDS['lease']): never its ID, only the tag."""
        live = self.live
        if live is None:
            return None
        idle = self.clock() - live["seen"]
        return {"tag": live["id"][:TAG_CHARS], "holder": live["holder"], "idle_s": round(idle, 2),
                "expires_s": round(max(0.0, self.idle_s - idle), 2)}
