"""A Foxglove WebSocket client for tests: connect with the Foxglove subprotocol, wait for control messages,
subscribe, and decode what arrives."""

import base64
import json
import struct
import time

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01  # binary opcode of the Foxglove WebSocket protocol: subscription id, log time, payload


def control(ws, op, timeout=5.0):
    """The next JSON control message with `op` (others are skipped)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        message = ws.recv(timeout=max(0.01, deadline - time.monotonic()))
        if isinstance(message, str) and json.loads(message)["op"] == op:
            return json.loads(message)
    raise AssertionError(f"no {op!r} within {timeout} s")


def advertised_until(ws, topics, advertised=None):
    """Channels advertised (topic -> channel) until every one of `topics` is among them."""
    advertised = {} if advertised is None else advertised
    while set(topics) - set(advertised):
        advertised.update({c["topic"]: c for c in control(ws, "advertise")["channels"]})
    return advertised


def subscribe(ws, advertised, wanted):
    """Subscribe to {subscription id: topic}."""
    ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": sid, "channelId": advertised[topic]["id"]} for sid, topic in wanted.items()]}))


def data(message):
    """(subscription id, log time ns, payload) of a binary message-data frame, or None for anything else."""
    if not isinstance(message, bytes) or message[0] != MESSAGE_DATA:
        return None
    sid, log_time = struct.unpack_from("<IQ", message, 1)
    return sid, log_time, message[13:]


class Schema:
    """An advertised channel's schema in the shape mcap's decoder factory reads (base64 FileDescriptorSet)."""

    def __init__(self, channel):
        self.name, self.encoding = channel["schemaName"], channel["schemaEncoding"]
        self.data = base64.b64decode(channel["schema"])
        self.id = channel["id"]
