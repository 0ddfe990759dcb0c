"""docs/recording.md documents every JSON topic's every field, and every topic, as recording.topics has them."""

import re
from pathlib import Path

import pytest

from flipwalker.recording.topics import JSON_TOPICS, TOPICS

DOC = (Path(__file__).resolve().parents[2] / "docs" / "recording.md").read_text()


def leaves(schema, prefix=""):
    """The dotted paths of a JSON Schema's leaf properties: acc.x, acc.y ..."""
    if "properties" not in schema:
        return [prefix]
    return [path for name, sub in schema["properties"].items() for path in leaves(sub, prefix + name + ".")]


def section(topic: str) -> str:
    """The doc's section whose heading names `topic`, up to the next heading."""
    match = re.search(r"^### [^\n]*`%s`[^\n]*\n(.*?)(?=^#|\Z)" % re.escape(topic), DOC, re.S | re.M)
    assert match, f"docs/recording.md has no section for {topic}"
    return match.group(1)


@pytest.mark.parametrize("topic", sorted(JSON_TOPICS))
def test_every_field_of_every_json_topic_is_documented(topic):
    text, schema = section(topic), JSON_TOPICS[topic]
    assert f"`{schema['title']}`" in DOC
    for path in leaves(schema):
        assert f"`{path.rstrip('.')}`" in text, (topic, path)


def test_every_topic_is_in_the_table():
    for topic in TOPICS:
        assert f"`{topic}`" in DOC, topic
