"""Fixtures: a real `flipwalker serve` subprocess over the twin, and Debian's chromium driven by Playwright."""

import os

import httpx
import pytest

from needs import unavailable
from panel_kit import ARGS, ARTIFACTS, CHROMIUM, TOKEN, start_serve
from polling import wait_for


@pytest.fixture(scope="module")
def served():
    """(panel URL, authorised httpx client) of `flipwalker serve --port 0` over the twin."""
    process, url = start_serve("--token", TOKEN)
    with httpx.Client(base_url=url, headers={"Authorization": "Bearer " + TOKEN}, timeout=10) as client:
        assert wait_for(lambda: client.get("/api/twin").json()["real_time_factor"] > 0, 10), "the twin is not running"
        yield url, client
    process.terminate()
    process.wait(timeout=10)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """A fresh chromium profile; skipped (or failed under FLIPWALKER_REQUIRE_ALL=1) without chromium."""
    if not os.path.exists(CHROMIUM):
        unavailable("Debian chromium not found at " + CHROMIUM)
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        unavailable("the playwright python package is not installed")
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM, headless=True,
            args=ARGS, viewport={"width": 1200, "height": 900})
        yield context
        context.close()


def free_lease(page, client):
    """Release the lease the page holds (the test knows where the page keeps it)."""
    lease = page.evaluate("sessionStorage.getItem('flipwalker-lease')")
    if lease:
        client.post("/api/command", json={"cmd": "release", "lease": lease})


@pytest.fixture
def panel(served, browser):
    """The panel, logged in through the token form, on a twin that was just stopped, cleared and reset; the
    lease is free when it starts and freed when it ends."""
    url, client = served
    cleared = client.post("/api/command", json={"cmd": "clear"})  # takes the lease, unless a test left one
    assert cleared.status_code == 200, cleared.text
    assert client.post("/api/command", json={"cmd": "release", "lease": cleared.json()["lease"]}).status_code == 200
    assert client.post("/api/twin/reset").status_code == 200
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(url)
    if page.locator("#login").is_visible():
        page.fill("#token", TOKEN)
        page.click("#login button")
    page.wait_for_selector("#link:text('online')", timeout=10000)
    yield page, client
    assert not errors, errors
    if not page.is_closed():
        free_lease(page, client)
        page.close()
