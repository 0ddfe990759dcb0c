"""docs/foxglove-layout.json: every panel it places is configured, and every topic and field it plots is one
the recording writes (so renaming a topic without the layout fails here)."""

import json
import re
from pathlib import Path

from flipwalker.recording.topics import JSON_TOPICS, TOPICS, WELL_KNOWN

LAYOUT = Path(__file__).resolve().parents[2] / "docs" / "foxglove-layout.json"
FIELDS = {"JointStates": r'joints\[:\]\{name=="[ab]"\}\.position', "PoseInFrame": r"pose\.position\.[xyz]"}
"""The fields of a well-known schema the layout may plot (any other fails)."""


def _panels(node):
    if isinstance(node, str):
        return [node]
    return _panels(node["first"]) + _panels(node["second"])


def _strings(value):
    """Every string in a JSON value, dict keys included (the 3D panel keys its topics by name)."""
    if isinstance(value, dict):
        return [s for k, v in value.items() for s in [k, *_strings(v)]]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    return [value] if isinstance(value, str) else []


def test_every_panel_placed_is_configured_and_every_configured_one_placed():
    doc = json.loads(LAYOUT.read_text())
    assert sorted(_panels(doc["layout"])) == sorted(doc["configById"])


def test_every_topic_and_field_the_layout_reads_is_recorded():
    doc = json.loads(LAYOUT.read_text())
    paths = [s for s in _strings(doc["configById"]) if s.startswith("/") and not s.startswith(("/move_base",
                                                                                               "/clicked", "/initial"))]
    topics_used = set()
    for path in paths:
        topic = max((t for t in TOPICS if path == t or path.startswith(t + ".")), key=len, default=None)
        assert topic is not None, path
        topics_used.add(topic)
        fields = path[len(topic) + 1:]
        if topic in JSON_TOPICS:
            node = JSON_TOPICS[topic]
            for name in fields.split(".") if fields else []:
                assert name in node["properties"], path
                node = node["properties"][name]
        elif fields:
            assert re.fullmatch(FIELDS[WELL_KNOWN[topic]], fields), path
    assert {"/scene", "/camera/onboard", "/commands", "/gait", "/legs", "/imu/a", "/battery", "/odom"} <= topics_used
