"""The safety contracts both bodies keep, written once: the served twin (`flipwalker serve`'s app over a
TwinRunner) and the firmware app (on the fake board) each answer them over real HTTP, to a client that is
killed (tests/killable_client.py: no goodbye, its keepalives just stop).

A contract talks to a `Body`: the URL and token it serves under, and every way in which the two bodies
differ, each a named field. Nothing else about the body is assumed; what is asserted is the API's answers
(records, /api/status) and, where the body lets a test see it, the hardware's own (wheel speeds or the
motor's PWM pin, segment poses or the kinematic world's flips).
"""

import time

import httpx

from flipwalker import protocol
from live_server import final_record, kill, killable
from polling import wait_for

OUTLAST_S = 1.0  # longer than protocol.DEADMAN_S: a motion that lasts this long lives on its keepalives alone
KILL_SLACK_S = 0.1  # from the kill to the cancel, beyond DEADMAN_S (its last keepalive came before the kill)
STILL_S = 1.0  # how long a stopped body must stay still to count as stopped
DRIVE = {"cmd": "drive", "left": 0.5, "right": 0.5, "duration": protocol.MAX_DRIVE_S}
FLIPS = {"cmd": "flip_forward", "steps": 100}  # far more than the test lasts: it ends by the deadman only


class Body:
    """One body behind the HTTP API as the contracts meet it.

    name, url, token: what it is and where it serves.
    wheels_driven(): the wheels turn as DRIVE asks, as the body tells (a predicate).
    wheels_at_rest(): the wheels have stopped, as the body tells.
    rest_s: how long after the cancel the wheels may take to come to rest (a physical wheel spins down; a
        PWM pin is cut at the tick that cancels).
    poll_s: how often to look (the stop is timed to this).
    pose(): a snapshot of where the body's parts are, for `moved`.
    moved(before, after): whether the body moved between two snapshots.
    flips_seen(): the flips the body's world has done so far, where it counts them independently of the
        controller (an int), else None.
    final_s: how long a flip sequence may take to wind down after the kill (its flip in the air lands).
    reset(): put the body back at its start between contracts (or nothing, where it has no such route).
    """

    def __init__(self, name, url, token, *, wheels_driven, wheels_at_rest, rest_s, poll_s, pose, moved,
                 flips_seen, final_s, reset):
        self.name, self.url, self.token = name, url, token
        self.wheels_driven, self.wheels_at_rest, self.rest_s, self.poll_s = (
            wheels_driven, wheels_at_rest, rest_s, poll_s)
        self.pose, self.moved, self.flips_seen, self.final_s, self.reset = pose, moved, flips_seen, final_s, reset

    def client(self):
        return httpx.Client(base_url=self.url, headers={"Authorization": "Bearer " + self.token}, timeout=10)

    def __repr__(self):
        return "<%s at %s>" % (self.name, self.url)


def _record(client, command_id):
    return client.get("/api/command/%d" % command_id).json()


def _flips_done(record):
    """k from a record's 'stopped after flip k/steps'."""
    assert record["status"] == protocol.CANCELLED and "stopped after flip" in record["reason"], record
    return int(record["reason"].split("stopped after flip ")[1].split("/")[0])


def a_killed_clients_drive_stops_within_the_deadman(body):
    """A drive lives past the deadman on its holder's keepalives; once they stop (the holder killed), it is
    cancelled by the deadman within DEADMAN_S + KILL_SLACK_S and the wheels come to rest."""
    body.reset()
    with body.client() as client:
        process, answer = killable(body.url, DRIVE, body.token)
        try:
            assert answer["status"] == protocol.RUNNING and answer["lease"], answer
            time.sleep(OUTLAST_S)  # the behaviour under test: only its keepalives keep it going this long
            assert _record(client, answer["id"])["status"] == protocol.RUNNING
            assert body.wheels_driven(), "%s: the wheels are not turning as driven" % body.name
            killed = kill(process)
            assert wait_for(lambda: _record(client, answer["id"])["status"] != protocol.RUNNING, 2.0, body.poll_s)
            stopped = time.monotonic() - killed
            record = _record(client, answer["id"])
            assert record["status"] == protocol.CANCELLED and record["reason"].startswith("deadman"), record
            assert stopped < protocol.DEADMAN_S + KILL_SLACK_S, (body.name, stopped)
            assert wait_for(body.wheels_at_rest, body.rest_s, body.poll_s), "%s: wheels still turning" % body.name
        finally:
            process.kill()
            client.post("/api/command", json={"cmd": "release", "lease": answer["lease"]})


def a_killed_clients_flip_sequence_stops_at_the_end_of_the_current_flip(body):
    """A flip sequence runs under its holder's lease (a second client may neither command nor clear); once the holder is killed mid-flip, the deadman lets the flip in the air land and runs no
    other: cancelled 'after flip 1' (or 2, had the next begun), the body lying flat or stacked, nothing
    running, and nothing moving after."""
    body.reset()
    with body.client() as client:
        before = body.flips_seen()
        process, answer = killable(body.url, FLIPS, body.token)
        try:
            assert answer["status"] == protocol.RUNNING, answer
            assert wait_for(lambda: client.get("/api/status").json()["config"]["pose"] == "flipping", 5.0), \
                "%s: no flip began" % body.name
            for other in ({"cmd": "flip_backward"}, {"cmd": "clear"}):  # a second client, without the lease
                refused = client.post("/api/command", json=other)
                assert refused.status_code == 409 and "lease held by" in refused.json()["reason"], refused.text
            assert _record(client, answer["id"])["status"] == protocol.RUNNING
            kill(process)
            record = final_record(client, answer["id"], body.final_s)
            done = _flips_done(record)
            assert 1 <= done <= 2, record  # the one in the air when the kill came (or the next, if it had begun)
            status = client.get("/api/status").json()
            assert status["config"]["pose"] in ("flat", "stacked") and status["current"] is None, status
            if before is not None:  # the body's own count agrees with the record
                assert body.flips_seen() - before == done, (body.name, body.flips_seen(), before, record)
            still = body.pose()
            time.sleep(STILL_S)  # the behaviour under test: nothing flips any more
            assert not body.moved(still, body.pose()), "%s moved after the sequence ended" % body.name
        finally:
            process.kill()
            client.post("/api/command", json={"cmd": "release", "lease": answer["lease"]})


CONTRACTS = [a_killed_clients_drive_stops_within_the_deadman,
             a_killed_clients_flip_sequence_stops_at_the_end_of_the_current_flip]
