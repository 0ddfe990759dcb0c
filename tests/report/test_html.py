"""`flipwalker report --html DIR`: the page has every table of the Markdown, row for row, refers only to files
beside it, its figures are PNGs made from real runs, and a bad folder is one line."""

from html.parser import HTMLParser

import pytest
from typer.testing import CliRunner

from flipwalker import report
from flipwalker.cli import app
from flipwalker.report import runs


class Page(HTMLParser):
    """The parts of the page the tests read: each table's rows (first cells) under its h2, every link."""

    def __init__(self):
        super().__init__()
        self.tables, self.links, self.tags, self.made = {}, [], set(), 0
        self._h2, self._title, self._rows, self._cell, self._in = None, None, None, None, set()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.add(tag)
        self.links += [attrs[k] for k in ("src", "href") if k in attrs]
        if tag == "h2":
            self._h2, self._title = "", None
        elif tag == "tbody":
            self._rows = self.tables.setdefault(self._title, [])
        elif tag == "tr" and self._rows is not None:
            self._rows.append(None)
        elif tag == "td" and self._rows is not None and self._rows[-1] is None:
            self._cell = ""
        elif tag == "p" and attrs.get("class") == "made":
            self.made += 1

    def handle_endtag(self, tag):
        if tag == "h2":
            self._title, self._h2 = self._h2, None
        elif tag == "tbody":
            self._rows = None
        elif tag == "td" and self._cell is not None:
            self._rows[-1], self._cell = self._cell, None

    def handle_data(self, data):
        if self._h2 is not None:
            self._h2 += data
        if self._cell is not None:
            self._cell += data


@pytest.fixture(scope="module")
def made(quick_page):
    folder, data = quick_page  # conftest.py: `flipwalker report --quick --json --html DIR`
    page = Page()
    page.feed((folder / "index.html").read_text())
    return folder, data, page


def markdown_rows(text):
    """{section title: [the quantity of each row]} of the report's Markdown."""
    out, section = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            section = out.setdefault(line[3:], [])
        elif line.startswith("| ") and not line.startswith(("| quantity", "| target")):  # not the headers
            section.append(line.split(" | ")[0][2:])
    return out


def test_every_table_of_the_markdown_is_on_the_page_row_for_row(made):
    folder, data, page = made
    text = (folder / "reproduction.md").read_text()
    assert text == report.markdown(data) + "\n"  # what --out writes
    tables = markdown_rows(text)
    calibrated = [data["calibration_columns"]["title"]] if data.get("calibration_columns") else []
    assert list(tables) == [s["title"] for s in data["sections"]] + calibrated and len(tables) > 10
    assert {t: page.tables.get(t) for t in tables} == tables  # the same rows, in the same order
    assert page.made >= len(tables) + 8  # a line on how each table and each figure was made
    assert "script" not in page.tags


def test_the_page_says_it_is_a_report_so_a_second_report_may_write_over_it(made):
    from flipwalker.cli.report import _html_folder
    from flipwalker.report.html import is_report

    folder, _, _ = made
    assert is_report(folder / "index.html")
    _html_folder(folder)  # an earlier report's folder is taken again (no exit)


def test_the_page_refers_only_to_files_beside_it_and_each_figure_is_a_png(made):
    import matplotlib.image

    folder, _, page = made
    files = [link for link in page.links if not link.startswith(("#", "data:"))]
    pngs = [f for f in files if f.endswith(".png")]
    assert set(files) - set(pngs) == {"reproduction.md"} and len(set(pngs)) > 8
    for name in set(files):
        assert "/" not in name and ":" not in name and (folder / name).is_file(), name  # no network, no ..
    for name in set(pngs):
        assert (folder / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        image = matplotlib.image.imread(folder / name)
        if "-frame-" in name:
            assert image.shape[:2] == (runs.FRAME[1], runs.FRAME[0]) and image.std() > 0.05  # not blank
    keys = {name.split("-frame-")[0] for name in pngs if "-frame-" in name}
    assert {"walk", "drive", "climb", "step", "gap", "grass", "coop"} <= keys
    assert {"energy.png", "surface.png", "gap-trajectory.png", "coop-trajectory.png"} <= set(pngs)


def test_a_hook_sees_every_tick_and_changes_nothing_and_the_key_frames_rerun_the_same_run():
    from flipwalker.experiments import run_gap

    trace = runs.Trace()
    plain, hooked = run_gap(), run_gap(frame_hook=trace)
    assert hooked == plain  # the same seeded run, phases and all
    assert trace.t[-1] == pytest.approx(plain.sim_seconds, abs=0.03) and len(trace.robots) == 1
    ax = trace.robots[0]["ax"]
    assert ax[-1] - ax[0] > 0.6 and trace.robots[0]["energy"][-1] > trace.robots[0]["energy"][0] > 0
    got = runs.traced(lambda hook: run_gap(frame_hook=hook), 0, 3)
    assert [t for t, _ in got["frames"]] == pytest.approx(runs.frame_times(trace, runs.phases(plain), 3))
    assert got["result"] == plain and got["phases"][0][0] == "flip to a bridge"


def test_key_frame_times_are_phase_starts_or_even_and_at_most_the_limit():
    trace = runs.Trace()
    trace.t = [0.02 * i for i in range(1, 501)]  # 10 s
    assert runs.frame_times(trace, [], 3) == pytest.approx([0.02, 5.01, 10.0])
    found = [("a", 0.0, 1.0), ("b", 1.0, 4.0), ("c", 4.0, 9.0)]
    assert runs.frame_times(trace, found, 6) == [0.0, 1.0, 4.0, 10.0]
    assert runs.frame_times(trace, found, 3) == [0.0, 4.0, 10.0]


def test_a_bad_html_folder_is_one_line_before_any_run(tmp_path):
    file = tmp_path / "page.html"
    file.write_text("mine")
    runner = CliRunner()
    for bad, says in ((file, "a file, not a folder"), (file / "sub", "cannot make the folder")):
        result = runner.invoke(app, ["report", "--quick", "--html", str(bad)])
        assert result.exit_code == 2 and says in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert file.read_text() == "mine"  # lost nothing
    busy = tmp_path / "photos"
    busy.mkdir()
    (busy / "index.html").write_text("<html>my own page</html>")
    result = runner.invoke(app, ["report", "--quick", "--html", str(busy)])
    assert result.exit_code == 2 and "not empty, and not a page of flipwalker report" in result.output
    assert (busy / "index.html").read_text() == "<html>my own page</html>"
