"""The panel's layout in a real browser (Debian chromium via Playwright) against `flipwalker serve`.

At laptop and desktop sizes everything an operator watches while driving is on screen at once, with no
scrolling and no hole in a column; on a phone it is one column under the sticky header with the e-stop.
Sizes come from the browser's own layout (bounding boxes), with the command log filled to its longest.
"""

from itertools import combinations

import pytest

# camera, pose sketch, 30 s plot, the controls (STOP among them), telemetry, command log
NEEDED = ("#camera", "#robot", "#plot", ".controls", "#tele", "#log")
HOLE = 60  # px: the most one box may start below the one above it (captions and margins are less)


def fill_log(page):
    """Eight commands in the log, all it keeps, so that it is measured at its longest."""
    for _ in range(8):
        page.click("button[data-cmd=clear]")
    page.wait_for_function("document.querySelectorAll('#log li').length === 8", timeout=10000)


def measure(page, selectors):
    """{selector: (left, top, right, bottom)} in viewport pixels."""
    boxes = {s: page.locator(s).bounding_box() for s in selectors}
    return {s: (b["x"], b["y"], b["x"] + b["width"], b["y"] + b["height"]) for s, b in boxes.items()}


def overlap(a, b):
    return min(a[2], b[2]) - max(a[0], b[0]) > 0.5 and min(a[3], b[3]) - max(a[1], b[1]) > 0.5


def holes(boxes, top):
    """(box, gap) for each box starting more than HOLE px below what is above it in its column."""
    found = []
    for name, box in boxes.items():
        above = [b[3] for b in boxes.values() if b[3] <= box[1] and min(b[2], box[2]) > max(b[0], box[0])]
        gap = box[1] - max(above, default=top)
        if gap > HOLE:
            found.append((name, round(gap)))
    return found


@pytest.mark.parametrize("width, height", [(1400, 950), (1280, 800), (1920, 1080)])
def test_desktop_shows_everything_without_scrolling(panel, width, height):
    page, _ = panel
    page.set_viewport_size({"width": width, "height": height})
    fill_log(page)
    boxes = measure(page, NEEDED + ("#estop", "button[data-cmd=stop]", "main"))
    main = boxes.pop("main")
    outside = {s: "bottom %.0f right %.0f" % (b[3], b[2]) for s, b in boxes.items()
               if b[0] < 0 or b[1] < 0 or b[2] > width or b[3] > height}
    assert not outside, (width, height, outside)
    needed = {s: boxes[s] for s in NEEDED}
    assert not [pair for pair in combinations(needed, 2) if overlap(*(needed[s] for s in pair))]
    assert not holes(needed, main[1]), holes(needed, main[1])
    size = page.evaluate("[document.documentElement.scrollWidth, document.documentElement.scrollHeight]")
    assert size[0] <= width and size[1] <= height + 1, size  # no scrollbar


def test_phone_is_one_column_under_the_sticky_estop(panel):
    page, _ = panel
    page.set_viewport_size({"width": 390, "height": 844})
    fill_log(page)
    sections = [page.locator("main > section").nth(i).bounding_box() for i in range(3)]
    assert {round(s["x"]) for s in sections} == {round(sections[0]["x"])}, sections
    assert all(a["y"] + a["height"] <= b["y"] for a, b in zip(sections, sections[1:])), sections
    assert page.evaluate("document.documentElement.scrollWidth") <= 390
    page.evaluate("window.scrollTo(0, document.documentElement.scrollHeight)")
    left, top, right, bottom = measure(page, ["#estop"])["#estop"]
    assert 0 <= top and bottom <= 844 and right <= 390
    # nothing is drawn over it: a tap at its centre reaches the e-stop
    assert page.evaluate("document.elementFromPoint(%f, %f).id" % ((left + right) / 2, (top + bottom) / 2)) == "estop"
