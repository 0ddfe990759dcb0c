"""Reading an MCAP file back in tests: its summary, every message by topic, Foxglove's protobuf ones decoded."""

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from flipwalker.recording.topics import TOPICS, WELL_KNOWN

PER_TICK = sorted(set(TOPICS) - {"/commands", "/camera/onboard", "/scene"})  # one message every gait tick


def read_mcap(path):
    """(summary, {topic: [(schema, message)]} in log-time order, {topic: [decoded protobuf]}, {name: metadata})."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
        f.seek(0)
        messages = {}
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            messages.setdefault(channel.topic, []).append((schema, message))
        f.seek(0)
        decoded = {}
        for _, channel, _, proto in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                topics=sorted(set(WELL_KNOWN) & set(messages))):
            decoded.setdefault(channel.topic, []).append(proto)
        f.seek(0)
        metadata = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    return summary, messages, decoded, metadata
