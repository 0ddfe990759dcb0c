"""Property-based fuzz of the command layer (CPython only: hypothesis). Derandomized, so every run is the same."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flipwalker import protocol
from test_controller import DT, Driver, make

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10 ** 6, 10 ** 6) | st.floats(allow_nan=True) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3),
    max_leaves=8)
names = st.sampled_from(sorted(protocol.COMMANDS) + ["", "bogus"])
arguments = st.dictionaries(st.sampled_from(["steps", "direction", "segment", "angle", "left", "right", "speed",
                                             "duration", "extra", "lease"]),
                            st.integers(-300, 300) | st.floats(-300, 300) | st.integers(10 ** 300, 10 ** 400)
                            | st.sampled_from(["a", "b", "forward", "x", "not-the-lease"]),
                            max_size=4)
commands = st.builds(lambda name, args: dict(args, cmd=name), names, arguments) | json_values
steps = st.lists(st.tuples(st.integers(0, 1), commands, st.integers(0, 40)), min_size=1, max_size=25)


@settings(max_examples=60, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(steps)
def test_any_command_sequence_keeps_every_rule(sequence):
    """Two clients, each keeping the lease its commands got; whatever they send, in any order, with any
    pauses (past the deadman, past the lease's idle time), every rule holds."""
    first, body = make()
    clients = [first, Driver(first.controller, "other")]
    controller = first.controller
    finals = {}
    for who, obj, ticks in sequence:
        client = clients[who]
        record = client.submit(obj)
        keys = set(record) - {"lease"} - ({"phases"} if record["cmd"] in protocol.MANEUVER_COMMANDS else set())
        assert keys == {"cmd", "id", "reason", "status"}, record  # (a maneuver also carries its phases)
        assert record["status"] in (protocol.QUEUED, protocol.RUNNING) + protocol.FINAL
        if record["status"] == protocol.REJECTED:
            assert isinstance(record["reason"], str) and record["reason"]
            assert "lease" not in record
        lease = controller.telemetry()["lease"]
        if record["cmd"] in protocol.LEASED_COMMANDS and record["status"] != protocol.REJECTED:
            assert lease is not None and lease["tag"] == client.lease[:4], "a command ran outside its lease"
        for _ in range(ticks):
            body.advance(DT)
            controller.tick()
        telemetry = controller.telemetry()
        assert sorted(telemetry) == sorted(protocol.TELEMETRY_FIELDS)
        assert telemetry["queue"] <= protocol.QUEUE_MAX
        for command_id in range(1, record["id"] + 1):
            out = controller.outcome(command_id)
            if out is None:
                continue
            if command_id in finals:
                assert out == finals[command_id], "a final outcome changed"
            elif out["status"] in protocol.FINAL:
                finals[command_id] = out
    limit = body.leg_limit
    assert all(abs(e[2]) <= limit for e in body.log if e[0] == "leg")
    assert all(abs(e[1]) <= 1 and abs(e[2]) <= 1 for e in body.log if e[0] == "wheels")
    controller.submit({"cmd": "stop"})
    assert body.duty == (0.0, 0.0)
    assert all(controller.outcome(i) is None or controller.outcome(i)["status"] in protocol.FINAL
               for i in range(1, controller.submit({"cmd": "stop"})["id"]))
