"""The panel's Stack button (driving stacked, docs/stacked-driving.md) in a real browser against `flipwalker
serve` over the twin: it sends `stack`, b ends upside down on the wheeled a, and the held drive carries it."""

import math
import time

from flipwalker.design.params import MODEL_L
from polling import wait_for


def test_the_stack_button_puts_b_on_a_and_the_drive_pad_then_carries_both(panel):
    page, client = panel
    sent = []
    page.on("request", lambda r: sent.append(r.post_data_json) if r.method == "POST" and "api/command" in r.url else None)
    page.click("button[data-cmd=stack]")
    page.wait_for_selector("#log li:first-child:text('stack')", timeout=5000)
    assert wait_for(lambda: "done" in page.inner_text("#log li:first-child"), 30), page.inner_text("#log")
    assert any(body and body.get("cmd") == "stack" for body in sent), sent
    config = client.get("/api/status").json()["config"]
    assert (config["pose"], config["top"]) == ("stacked", "b"), config
    start = client.get("/api/twin").json()["segments"]
    a, b = start["a"]["pos"], start["b"]["pos"]
    assert math.hypot(a[0] - b[0], a[1] - b[1]) < MODEL_L.segment_length / 8 and b[2] - a[2] > 0.02
    page.eval_on_selector("#duty", "e => { e.value = 1; }")
    page.hover("button[data-drive=up]")
    page.mouse.down()
    time.sleep(1.5)  # the drive under test: held this long
    page.mouse.up()
    end = client.get("/api/twin").json()["segments"]
    moved = [math.hypot(end[s]["pos"][0] - start[s]["pos"][0], end[s]["pos"][1] - start[s]["pos"][1]) for s in "ab"]
    assert min(moved) > 0.1, moved  # both went: b rode along on a
    a, b = end["a"]["pos"], end["b"]["pos"]
    assert math.hypot(a[0] - b[0], a[1] - b[1]) < MODEL_L.segment_length / 8 and b[2] - a[2] > 0.02
