"""The panel in a real browser (Debian chromium via Playwright) against `flipwalker serve` over the twin.

Each test clicks what a user clicks and then checks the twin itself (segment poses from /api/twin, wheel
and leg readings from /api/status), not the page's own idea of what happened.
"""

import math
import time

import pytest

from flipwalker import protocol
from flipwalker.design.params import MODEL_L
from panel_kit import ARTIFACTS, TOKEN, start_serve
from polling import wait_for


def status(client):
    return client.get("/api/status").json()


def segments(client):
    return client.get("/api/twin").json()["segments"]


def heading(client):
    """Direction the robot faces (from b's centre to a's) in degrees, counter-clockwise seen from above."""
    a, b = (segments(client)[s]["pos"] for s in "ab")
    return math.degrees(math.atan2(a[1] - b[1], a[0] - b[0]))


def hold(page, button, seconds):
    page.hover("button[data-drive=%s]" % button)
    page.mouse.down()
    time.sleep(seconds)
    page.mouse.up()


def test_token_form_once_per_session(served, browser):
    url, _ = served
    page = browser.new_page()
    page.goto(url)
    assert page.locator("#login").is_visible()
    page.fill("#token", "wrong")
    page.click("#login button")
    page.wait_for_selector("#login[open]", timeout=5000)  # asked again, told what to paste (not the API's text)
    assert page.inner_text("#loginmsg") == ("Wrong token: paste the token printed by flipwalker serve (the robot's: "
                                            "by flipwalker firmware build).")
    page.fill("#token", TOKEN)
    page.click("#login button")
    page.wait_for_selector("#link:text('online')", timeout=10000)
    page.reload()
    page.wait_for_selector("#link:text('online')", timeout=10000)
    assert not page.locator("#login").is_visible()  # kept in sessionStorage
    assert "pose" in page.inner_text("#tele")
    page.close()


def test_flip_forward_button_walks_one_cycle(panel):
    page, client = panel
    start = segments(client)
    a0, b0 = (start[s]["pos"] for s in "ab")
    heading = [a0[0] - b0[0], a0[1] - b0[1]]
    norm = math.hypot(*heading)
    heading = [heading[0] / norm, heading[1] / norm]
    page.fill("#steps", "4")
    page.click("button[data-cmd=flip_forward]")
    page.wait_for_selector("#mode:text('flipping')", timeout=5000)
    page.wait_for_selector("#log li:first-child:text('done')", timeout=60000)
    end = segments(client)
    # The gait's cycle: each segment flips over the other twice. Pivoting on the segment ends that is two
    # segment lengths forward for each: not a robot thrown about, and only a little sideways drift.
    for s in "ab":
        moved = [end[s]["pos"][i] - start[s]["pos"][i] for i in range(2)]
        ahead = moved[0] * heading[0] + moved[1] * heading[1]
        sideways = abs(moved[1] * heading[0] - moved[0] * heading[1])
        assert 1.6 * MODEL_L.segment_length < ahead < 2.4 * MODEL_L.segment_length, (s, ahead)
        assert sideways < 0.2 * MODEL_L.segment_length, (s, sideways)
    a1, b1 = end["a"]["pos"], end["b"]["pos"]
    assert (a1[0] - b1[0]) * heading[0] + (a1[1] - b1[1]) * heading[1] > 0  # a leads again, as at the start
    config = status(client)["config"]
    assert config["pose"] == "flat" and config["lead"] == "a"


def test_step_button_stacks_one_segment_on_the_other(panel):
    page, client = panel
    page.click("button[data-cmd=step][data-direction=forward]")
    page.wait_for_selector("#log li:first-child:text('done')", timeout=30000)
    end = segments(client)
    a, b = end["a"]["pos"], end["b"]["pos"]
    assert math.hypot(a[0] - b[0], a[1] - b[1]) < MODEL_L.segment_length / 8  # one above the other
    assert abs(a[2] - b[2]) > 0.02
    assert status(client)["config"]["pose"] == "stacked"
    page.wait_for_selector("#pose:text('stacked')", timeout=5000)
    top, bottom = (page.locator("#seg-%s polygon" % s).bounding_box() for s in ("b", "a"))
    middle = {k: (box["x"] + box["width"] / 2, box["y"] + box["height"] / 2) for k, box in (("b", top), ("a", bottom))}
    assert middle["b"][1] < middle["a"][1] - 0.5 * bottom["height"]  # drawn as it stands: b on top of a
    assert abs(middle["b"][0] - middle["a"][0]) < 0.3 * bottom["width"]
    page.screenshot(path=str(ARTIFACTS / "panel-stacked.png"))


def test_leg_buttons_move_that_leg(panel):
    page, client = panel
    page.fill("#angle", "60")
    page.click("button[data-cmd=leg][data-segment=a]")
    assert wait_for(lambda: abs(status(client)["legs"]["a"] - 60) < 5, 10), status(client)["legs"]
    assert abs(status(client)["legs"]["b"]) < 5
    page.fill("#angle", "200")  # the panel sends it; the protocol refuses it; nothing moves
    page.click("button[data-cmd=leg][data-segment=b]")
    page.wait_for_selector("#log li:first-child:text('out of range')", timeout=5000)
    time.sleep(0.3)  # nothing to wait for: the leg is given the time to move, and must not
    assert abs(status(client)["legs"]["b"]) < 5


def test_hold_to_drive_and_a_stale_drive_stops(panel):
    page, client = panel
    start = segments(client)["a"]["pos"]
    page.hover("button[data-drive=up]")
    page.mouse.down()
    time.sleep(3 * protocol.DEADMAN_S)  # held longer than the deadman: only the refreshes keep it going
    assert abs(status(client)["wheels"]["left"]) > 1.0, status(client)["wheels"]
    now, facing = segments(client)["a"]["pos"], math.radians(heading(client))
    ahead = (now[0] - start[0]) * math.cos(facing) + (now[1] - start[1]) * math.sin(facing)
    assert ahead > 0.02, ahead  # the up arrow drives it forward
    page.route("**/api/command", lambda route: route.abort())  # the link dies while the button is held
    lost = time.monotonic()
    assert wait_for(lambda: abs(status(client)["wheels"]["left"]) < 0.3, protocol.DEADMAN_S + 1.0), \
        "wheels still turning %.1f s after the refreshes stopped" % (time.monotonic() - lost)
    page.mouse.up()
    page.unroute("**/api/command")


def test_turn_buttons_turn_left_and_right(panel):
    page, client = panel
    page.eval_on_selector("#duty", "e => { e.value = 1; }")
    start = heading(client)
    hold(page, "left", 1.5)
    assert wait_for(lambda: abs(status(client)["wheels"]["left"]) < 0.3, protocol.DEADMAN_S + 1.0)
    left = heading(client)
    assert left - start > 3, (start, left)  # counter-clockwise seen from above (flat, b drags: ~5 deg/s)
    hold(page, "right", 1.5)
    assert wait_for(lambda: abs(status(client)["wheels"]["left"]) < 0.3, protocol.DEADMAN_S + 1.0)
    assert heading(client) - left < -3, (left, heading(client))


def test_arrow_keys_drive_while_held(panel):
    page, client = panel
    page.keyboard.down("ArrowUp")
    assert wait_for(lambda: abs(status(client)["wheels"]["left"]) > 1.0, 2.0), status(client)["wheels"]
    time.sleep(1.0)  # held past the deadman: only the key's repeats keep it going
    assert abs(status(client)["wheels"]["left"]) > 1.0
    page.keyboard.up("ArrowUp")
    released = time.monotonic()
    assert wait_for(lambda: abs(status(client)["wheels"]["left"]) < 0.3, protocol.DEADMAN_S + 1.0)
    assert time.monotonic() - released < protocol.DEADMAN_S + 1.0


def test_estop_stops_and_latches_until_clear(panel):
    page, client = panel
    page.click("button[data-cmd=flip_forward]")
    page.wait_for_selector("#mode:text('flipping')", timeout=5000)
    assert wait_for(lambda: status(client)["config"]["pose"] == "flipping", 5), status(client)  # in the air
    page.screenshot(path=str(ARTIFACTS / "panel.png"))
    page.click("#estop")
    page.wait_for_selector("#mode:text('E-STOP latched')", timeout=5000)
    record = status(client)
    assert record["estop"] is True and record["current"] is None
    legs = record["legs"]
    time.sleep(0.8)  # nothing to wait for: the legs are given the time to sag, and must not
    assert status(client)["legs"] == pytest.approx(legs, abs=3.0)  # the servos hold where they were
    # a segment the e-stop caught part-lifted may still settle under gravity: judge the refused command from rest
    poses = [segments(client)]
    assert wait_for(lambda: poses.append(segments(client)) or all(
        math.dist(poses[-1][s]["pos"], poses[-2][s]["pos"]) < 0.002 for s in "ab"), 5, period=0.3)
    pose = poses[-1]
    page.click("button[data-cmd=flip_forward]")
    page.wait_for_selector("#log li:first-child:text('emergency stop')", timeout=5000)
    assert status(client)["current"] is None
    time.sleep(0.5)  # nothing to wait for: the refused flip is given the time to move it, and must not
    for s in "ab":
        assert math.dist(segments(client)[s]["pos"], pose[s]["pos"]) < 0.03
    page.click("button[data-cmd=clear]")
    assert wait_for(lambda: status(client)["estop"] is False, 5)
    page.click("button[data-cmd=leg][data-segment=a]")
    page.wait_for_selector("#log li:first-child:text('running'), #log li:first-child:text('done')", timeout=5000)


def test_keyboard_starts_a_flip_and_space_stops_it(panel):
    page, client = panel
    page.keyboard.press("f")
    page.wait_for_selector("#mode:text('flipping')", timeout=5000)
    running = status(client)["current"]
    page.keyboard.press(" ")
    assert wait_for(lambda: status(client)["current"] is None, 2)
    record = client.get("/api/command/%d" % running).json()
    assert record["status"] == "cancelled" and "stop" in record["reason"]
    page.keyboard.press("Escape")
    assert wait_for(lambda: status(client)["estop"], 2)
    page.keyboard.press("c")
    assert wait_for(lambda: not status(client)["estop"], 2)


def test_the_same_panel_drives_a_robot_through_serve_robot(panel, browser):
    """`flipwalker serve --robot URL`: the robot here is the twin's server, reached over HTTP like an ESP32."""
    robot, client = panel
    robot.close()  # the page on the twin's server itself is not needed
    process, url = start_serve("--robot", str(client.base_url), "--robot-token", TOKEN, "--token", "proxy")
    try:
        page = browser.new_page()
        page.goto(url + "#token=proxy")
        page.wait_for_selector("#link:text('online')", timeout=10000)
        page.fill("#angle", "-40")
        page.click("button[data-cmd=leg][data-segment=b]")
        assert wait_for(lambda: abs(status(client)["legs"]["b"] + 40) < 5, 10), status(client)["legs"]
        page.wait_for_function("document.getElementById('camera').naturalWidth === 320", timeout=15000)
        page.wait_for_selector("#view-chase:text('chase: twin only')", timeout=5000)  # a robot has no chase camera
        assert page.locator("#view-chase").is_disabled()
        lease = page.evaluate("sessionStorage.getItem('flipwalker-lease')")  # the twin's, through the proxy
        page.close()
        if lease:  # freed here too: the page's own release on pagehide may not pass the proxy before it ends
            client.post("/api/command", json={"cmd": "release", "lease": lease})
    finally:
        process.terminate()
        process.wait(timeout=10)


def test_phone_layout_and_screenshot(served, browser):
    url, client = served
    page = browser.new_page()
    page.set_viewport_size({"width": 390, "height": 844})
    page.goto(url + "#token=" + TOKEN)
    page.wait_for_selector("#link:text('online')", timeout=10000)
    assert client.post("/api/twin/reset").status_code == 200
    page.wait_for_function("document.getElementById('camera').naturalWidth === 320", timeout=15000)
    for selector in ("#estop", "button[data-cmd=stop]", "button[data-drive=up]"):
        box = page.locator(selector).bounding_box()
        assert box["x"] >= 0 and box["x"] + box["width"] <= 390 and box["height"] >= 40, (selector, box)
    assert page.evaluate("document.documentElement.scrollWidth") <= 390  # nothing wider than the phone
    page.screenshot(path=str(ARTIFACTS / "panel-phone.png"), full_page=True)
    page.close()


def test_the_panel_shows_who_drives_and_takes_over_once_the_lease_is_free(panel):
    page, client = panel
    page.fill("#angle", "20")
    page.click("button[data-cmd=leg][data-segment=a]")
    page.wait_for_selector("#lease:text('you drive')", timeout=5000)
    assert wait_for(lambda: abs(status(client)["legs"]["a"] - 20) < 5, 5), status(client)["legs"]  # there first
    assert not page.locator("#takeover").is_visible()
    mine = page.evaluate("sessionStorage.getItem('flipwalker-lease')")
    assert status(client)["lease"]["tag"] == mine[:4]
    refused = client.post("/api/command", json={"cmd": "drive", "left": 1, "right": 1})  # a second client
    assert refused.status_code == 409 and "lease held by" in refused.json()["reason"]
    assert client.post("/api/command", json={"cmd": "release", "lease": mine}).status_code == 200
    taken = client.post("/api/command", json={"cmd": "clear"}).json()["lease"]  # someone else drives now
    page.wait_for_selector("#lease:text('driven by 127.0.0.1')", timeout=5000)
    assert page.locator("#takeover").is_visible() and page.locator("#takeover").is_disabled()
    page.fill("#angle", "45")
    page.click("button[data-cmd=leg][data-segment=a]")  # refused, and it says why
    page.wait_for_selector("#log li:first-child:text('lease held by')", timeout=5000)
    time.sleep(0.3)  # nothing to wait for: the refused leg is given the time to move, and must not
    assert abs(status(client)["legs"]["a"] - 20) < 5
    client.post("/api/command", json={"cmd": "release", "lease": taken})
    page.wait_for_selector("#lease:text('nobody drives')", timeout=5000)
    assert page.locator("#takeover").is_enabled()
    page.click("#takeover")
    page.wait_for_selector("#lease:text('you drive')", timeout=5000)
    page.click("button[data-cmd=leg][data-segment=a]")
    assert wait_for(lambda: abs(status(client)["legs"]["a"] - 45) < 5, 10), status(client)["legs"]


def test_a_flip_walk_stops_after_the_current_flip_when_the_panels_link_dies(panel):
    page, client = panel
    page.fill("#steps", "20")
    page.click("button[data-cmd=flip_forward]")
    page.wait_for_selector("#mode:text('flipping')", timeout=5000)
    time.sleep(2 * protocol.DEADMAN_S)  # longer than the deadman: the panel's keepalives carry it
    assert status(client)["current"] is not None
    running = status(client)["current"]
    page.route("**/api/command", lambda route: route.abort())  # the tab's commands (keepalives too) are gone
    try:
        assert wait_for(lambda: client.get("/api/command/%d" % running).json()["status"] != "running", 15)
        record = client.get("/api/command/%d" % running).json()
        assert record["status"] == "cancelled" and "stopped after flip" in record["reason"], record
        assert int(record["reason"].split("flip ")[-1].split("/")[0]) <= 3, record
        assert status(client)["config"]["pose"] in ("flat", "stacked")
    finally:
        page.unroute("**/api/command")


def first_jpeg(client, camera):
    """The first frame of /stream?camera=..., as a PIL image."""
    import io

    from PIL import Image

    data = b""
    with client.stream("GET", "/stream", params={"camera": camera}) as response:
        assert response.status_code == 200, response.status_code
        for chunk in response.iter_bytes():
            data += chunk
            start = data.find(b"\xff\xd8")
            end = data.find(b"\xff\xd9", start)
            if start >= 0 and end > start:
                return Image.open(io.BytesIO(data[start:end + 2])).convert("RGB")
            assert len(data) < 10 ** 6
    raise AssertionError("the %s stream ended before a frame" % camera)


PLOT_PIXELS = """() => {   // (x, y) of every pixel of leg a's colour (#1a73e8) in the plot's canvas
  const c = document.getElementById('plot'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const found = [];
  for (let i = 0; i < d.length; i += 4)
    if (Math.abs(d[i] - 26) < 30 && Math.abs(d[i + 1] - 115) < 30 && d[i + 2] > 200) found.push([(i / 4) % c.width, Math.floor(i / 4 / c.width)]);
  return {found, width: c.width, height: c.height};
}"""


def test_the_chase_camera_and_the_live_plot_of_power_and_legs(panel):
    import numpy as np

    page, client = panel
    page.wait_for_function("!document.getElementById('view-chase').disabled", timeout=5000)  # over the twin
    page.click("#view-chase")
    page.wait_for_function("document.getElementById('camera').src.includes('camera=chase')"
                           " && document.getElementById('camera').naturalWidth === 320", timeout=15000)
    assert "on" in page.get_attribute("#view-chase", "class")
    page.fill("#angle", "90")
    page.click("button[data-cmd=leg][data-segment=a]")
    assert wait_for(lambda: abs(status(client)["legs"]["a"] - 90) < 5, 10), status(client)["legs"]
    seen = {}

    def drawn_at_90():  # telemetry (10 Hz) with the leg there across the plot's last 12 px (0.56 s)
        plot = page.evaluate(PLOT_PIXELS)
        right = [y for x, y in plot["found"] if x > plot["width"] - 12]  # the newest samples: leg a at +90 degrees
        half = plot["height"] / 2
        seen.update(right=right, expected=1.5 * half - 90 / 135 * (half / 2 - 6))
        return right and abs(sorted(right)[len(right) // 2] - seen["expected"]) < 3  # median: the line's

    assert wait_for(drawn_at_90, 5, 0.1), seen
    assert int(page.get_attribute("#plot", "data-samples")) > 10
    page.screenshot(path=str(ARTIFACTS / "panel-chase.png"), full_page=True)
    chase, onboard = first_jpeg(client, "chase"), first_jpeg(client, "onboard")
    assert chase.size == onboard.size == (320, 240)
    assert np.abs(np.asarray(chase, float) - np.asarray(onboard, float)).mean() > 20  # another view
    assert client.get("/stream", params={"camera": "above"}).status_code == 422
    page.click("#view-onboard")
    page.wait_for_function("!document.getElementById('camera').src.includes('camera=')", timeout=5000)


def test_the_api_docs_render_with_nothing_but_the_server(served, browser):
    """/docs (Swagger UI) and its assets come from the server itself: with every other host cut off (no
    internet, as on the robot's access point) it still lists the API's routes."""
    url, _ = served
    page = browser.new_page()
    outside = []

    def only_the_server(route):
        if route.request.url.startswith(url):
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    page.route("**/*", only_the_server)
    page.goto(url + "docs")
    page.wait_for_selector(".opblock-summary-path[data-path='/api/command']", timeout=15000)
    assert page.locator(".opblock").count() >= len(protocol.ROUTES) - 1  # every API route (the panel is hidden)
    assert outside == []
    page.close()


def test_swaggers_try_it_out_sends_the_token(served, browser):
    """/docs: Authorize with the token, then "Try it out" on /api/status gets 200 (the gate answers 401 to a
    request without it), and the curl Swagger shows carries the bearer header."""
    url, _ = served
    page = browser.new_page()
    page.goto(url + "docs")
    page.click("button.authorize", timeout=15000)
    page.fill(".auth-container input", TOKEN)
    page.click(".auth-btn-wrapper button.authorize")
    page.click(".auth-btn-wrapper button.btn-done")
    page.click(".opblock-summary-path[data-path='/api/status']")
    page.click(".try-out__btn")
    page.click("button.execute")
    status = page.locator(".live-responses-table tbody .response-col_status").first
    status.wait_for(timeout=10000)
    assert status.inner_text().strip() == "200"
    assert f"Authorization: Bearer {TOKEN}" in page.inner_text(".curl-command")
    page.close()


def test_the_robot_selector_moves_the_panel_to_the_other_robot(browser):
    process, url = start_serve("--robots", "2", "--token", TOKEN)
    try:
        page = browser.new_page()
        page.goto(url + "#token=" + TOKEN)
        page.wait_for_selector("#robots:not([hidden]) option[value='r2']", state="attached", timeout=10000)
        assert page.eval_on_selector("#robots", "s => s.value") == "r1"
        page.select_option("#robots", "r2")
        page.wait_for_url("**/r2/**", timeout=10000)
        page.wait_for_selector("#link:text('online')", timeout=10000)  # the token kept, robot 2's API
        assert page.eval_on_selector("#robots", "s => s.value") == "r2"
        page.close()
    finally:
        process.terminate()
        process.wait(timeout=10)
