"""Tests that need something outside Python (chromium, node, a GL library) skip without it, except in CI."""

import os

import pytest


def unavailable(reason):
    """Skip the test for `reason`; fail it instead where FLIPWALKER_REQUIRE_ALL=1 (CI installs everything)."""
    if os.environ.get("FLIPWALKER_REQUIRE_ALL") == "1":
        pytest.fail(reason + " (FLIPWALKER_REQUIRE_ALL=1)")
    pytest.skip(reason)
