"""The ground station: an HTTP client of the firmware's own server, over a real TCP socket on 127.0.0.1,
running as a task in the board's event loop, and the walk it makes through the API as an operator would.

One request per connection (Connection: close, as the firmware answers), the token in the header, JSON
both ways. The walk is experiments.walk.run_flip's through the API: `step` commands one after the other,
each polled to its outcome every gait tick and kept alive (keepalive under the lease) well within the
deadman; the same measurement (experiments.harness.Measured) over the same twin.
"""

import asyncio
import errno
import json

from flipwalker import protocol
from flipwalker.experiments.harness import STEP, STEP_TIMEOUT_S, Measured
from flipwalker.gait import GAIT_DT

KEEPALIVE_S = protocol.DEADMAN_S / 3  # a sign of life this often while a step runs
BOOT_S = 10.0  # board seconds the firmware's server has to come up


class ApiError(RuntimeError):
    """The firmware's API answered something a walk cannot go on from."""


class Link:
    """Requests to the firmware at 127.0.0.1:`port` with `token`, through the board's `radio` (none while its
    link is down); `requests` counts them."""

    def __init__(self, port, token, radio=None):
        self.port, self.token, self.radio = port, token, radio
        self.requests = 0

    async def request(self, method, path, body=None):
        """(HTTP status, decoded JSON answer) of one request."""
        data = b"" if body is None else json.dumps(body).encode()
        head = ["%s %s HTTP/1.1" % (method, path), "Host: 127.0.0.1:%d" % self.port,
                "%s: Bearer %s" % (protocol.TOKEN_HEADER, self.token), "Connection: close"]
        if body is not None:
            head += ["Content-Type: application/json", "Content-Length: %d" % len(data)]
        if self.radio is not None and not self.radio.up:
            raise OSError(errno.EHOSTUNREACH, "no route to the robot: its Wi-Fi link is down")
        reader, writer = await asyncio.open_connection("127.0.0.1", self.port)
        self.requests += 1
        try:
            writer.write(("\r\n".join(head) + "\r\n\r\n").encode() + data)
            await writer.drain()
            raw = await reader.read()
        finally:
            writer.close()
            await writer.wait_closed()
        top, _, payload = raw.partition(b"\r\n\r\n")
        status = int(top.split(b" ", 2)[1])
        return status, json.loads(payload) if payload else None

    async def ready(self, clock):
        """Wait until the firmware answers /api/status in run mode (it boots first); ApiError if not."""
        end = clock.now() + BOOT_S
        while clock.now() < end:
            try:
                status, answer = await self.request("GET", "/api/status")
            except OSError:  # not listening yet
                await asyncio.sleep(GAIT_DT)
                continue
            if status != 200:
                raise ApiError("the firmware answers %d: %s" % (status, (answer or {}).get("error")))
            return answer
        raise ApiError("the firmware's server did not come up within %g s" % BOOT_S)


def outcome_of(record):
    """A final command record as run_flip's outcome string: 'done', else 'STATUS: reason'."""
    if record["status"] == protocol.DONE:
        return protocol.DONE
    return "%s: %s" % (record["status"], record.get("reason") or record.get("error"))


async def command(link, clock, obj, lease=None, timeout=STEP_TIMEOUT_S):
    """Send one motion command and follow it to its outcome; (outcome, lease). It keeps the lease alive
    while it runs; past `timeout` s of board time it sends `stop` and says it failed."""
    sent = dict(obj, **({protocol.LEASE: lease} if lease else {}))
    status, record = await link.request("POST", "/api/command", sent)
    lease = record.get("lease", lease) if isinstance(record, dict) else lease
    if status not in (200, 202):
        return "rejected (%d): %s" % (status, (record or {}).get("reason") or (record or {}).get("error")), lease
    end, alive = clock.now() + timeout, clock.now()
    while record["status"] not in protocol.FINAL:
        if clock.now() >= end:
            await link.request("POST", "/api/command", {"cmd": "stop", protocol.LEASE: lease})
            return "failed: timeout after %.1f s" % timeout, lease
        await asyncio.sleep(GAIT_DT)
        if clock.now() - alive >= KEEPALIVE_S - 1e-9:
            await link.request("POST", "/api/command", {"cmd": "keepalive", protocol.LEASE: lease})
            alive = clock.now()
        number = record["id"]
        status, record = await link.request("GET", "/api/command/%d" % number)
        if status != 200:
            raise ApiError("command #%d: the firmware answers %d: %s" % (number, status, record))
    return outcome_of(record), lease


class Walked:
    """What experiments.harness.Measured reads of a run: the twin and its robot, and the firmware's own
    sequencer (read off the board, as a debugger would, for its flip counters)."""

    def __init__(self, twin, design, seed, trial, probe):
        self.twin, self.design, self.seed, self.trial = twin, design, seed, trial
        self.probe, self.operator_s = probe, 0.0

    @property
    def sequencer(self):
        return self.probe()


async def walk(link, clock, run, cycles):
    """Flip-walk `cycles` cycles through the API, as run_flip does through the Sequencer; the RunResult."""
    await link.ready(clock)
    start = Measured(run)
    outcome, flips, lease = protocol.DONE, 0, None
    while flips < 4 * cycles:
        outcome, lease = await command(link, clock, STEP, lease)
        flips += 1
        if outcome != protocol.DONE:
            break
    return start.result("flip", flips / 4.0, outcome)
