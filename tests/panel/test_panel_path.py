"""The panel's path plot in a real browser: a step drawn from above as the odometry's trace and, over the twin,
the truth's beside it (from /api/twin); through `serve --robot` (a robot: no truth) the odometry alone."""

from panel_kit import TOKEN, start_serve
from polling import wait_for

STEP = "button[data-cmd=step][data-direction=forward]"
COLOURS = """() => {   // per trace colour (odometry #1a73e8, truth #34a853): its pixels' x and y ranges, px
  const c = document.getElementById('plot'), d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const out = {};
  for (const [name, rgb] of [['odom', [26, 115, 232]], ['truth', [52, 168, 83]]]) {
    const xs = [], ys = [];
    for (let i = 0; i < d.length; i += 4)
      if (rgb.every((v, k) => Math.abs(d[i + k] - v) < 12)) { xs.push((i / 4) % c.width); ys.push(Math.floor(i / 4 / c.width)); }
    out[name] = xs.length ? [Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys)] : null;
  }
  return out;
}"""


def walk_a_step(page, client):
    """The path tab, a step forward, and the odometry's pose once the step is done."""
    page.click("button[data-plot=path]")
    assert page.locator("#key-path").is_visible() and not page.locator("#key-time").is_visible()
    page.click(STEP)
    assert wait_for(lambda: client.get("/api/status").json()["odom"]["x"] > 0.1, 15)
    odom = client.get("/api/status").json()["odom"]
    page.wait_for_function("path.odom.length >= 2 && path.odom[path.odom.length - 1][0] === %r" % odom["x"],
                           timeout=5000)
    return odom


def test_a_step_draws_the_odometrys_path_and_the_twins_truth_beside_it(panel):
    page, client = panel
    odom = walk_a_step(page, client)
    page.wait_for_function("path.truth.length >= 2", timeout=5000)
    truth = page.evaluate("path.truth[path.truth.length - 1]")
    true = client.get("/api/twin").json()["true_odom"]
    assert abs(truth[0] - true["x"]) < 0.01 and abs(truth[0] - odom["x"]) < 0.03 and abs(truth[1]) < 0.02
    assert page.locator("#key-truth").is_visible()
    drawn = page.evaluate(COLOURS)  # both traces run forward from the origin: wide, and about level
    assert drawn["odom"][0] > 60 and drawn["odom"][1] < 12, drawn
    assert drawn["truth"][0] > 40 and drawn["truth"][1] < 25, drawn
    assert page.get_attribute("#plot", "data-odom") == str(page.evaluate("path.odom.length"))


def test_through_a_robot_the_path_is_the_odometry_alone(panel, browser):
    robot, client = panel
    robot.close()
    process, url = start_serve("--robot", str(client.base_url), "--robot-token", TOKEN, "--token", "proxy")
    try:
        page = browser.new_page()
        page.goto(url + "#token=proxy")
        page.wait_for_selector("#link:text('online')", timeout=10000)
        page.wait_for_selector("#view-chase:text('chase: twin only')", timeout=5000)  # /api/twin answered 404
        walk_a_step(page, client)
        assert page.evaluate("path.truth.length") == 0 and not page.locator("#key-truth").is_visible()
        drawn = page.evaluate(COLOURS)
        assert drawn["odom"][0] > 60 and drawn["truth"] is None, drawn
        page.close()
    finally:
        process.terminate()
        process.wait(timeout=10)
