"""`flipwalker sweep EXPERIMENT --param NAME=SPEC`: params in mm as `flipwalker design` takes them, one red
line for bad input (before anything runs), the summary, JSON and the figure beside eq. (3)."""

import http.server
import json
import socket
import threading
import time

import pytest
from typer.testing import CliRunner

from flipwalker import sweeps
from flipwalker.cli import app
from flipwalker.cli.sweep import parse_params
from flipwalker.design.climbing import climbing_height
from flipwalker.design.params import MODEL_S
from flipwalker.sweeps import Sweep

runner = CliRunner()
WALK = ["sweep", "walk", "--model", "S", "--param", "cycles=1"]


def one_line(result, code=2):
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1, result.output
    return result.output


def test_params_are_read_in_the_design_options_units_under_any_of_their_names():
    params, axes = parse_params("walk", ["leg=130:150:10", "servo-torque=1,2.06", "mass=500", "terrain=floor,rocks",
                                         "cycles=1,2"])
    assert params["leg_length"] == pytest.approx([0.13, 0.14, 0.15])
    assert params["servo_stall_torque"] == [1.0, 2.06] and params["mass"] == pytest.approx([0.5])
    assert params["terrain"] == ["floor", "rocks"] and params["cycles"] == [1, 2]
    assert axes["leg_length"].unit == "mm" and axes["leg_length"].factor == pytest.approx(1e3)
    assert parse_params("walk", ["leg_length=130"])[0] == parse_params("walk", ["leg=130"])[0]


def test_the_same_inputs_are_the_same_point_however_they_are_spelled():
    a = Sweep("walk", MODEL_S, {"leg_length": [0.13], "cycles": [1]}, (0,)).points()
    b = Sweep("walk", MODEL_S, {"cycles": [1.0], "leg_length": [0.13], "servo_offset": [MODEL_S.servo_offset]},
              (0,)).points()
    assert [p.key for p in a] == [p.key for p in b]
    assert a[0].key != Sweep("walk", MODEL_S, {"leg_length": [0.13]}, (0,)).points()[0].key  # cycles 2


@pytest.mark.parametrize("args", [
    ["--param", "leg=150:130:10"], ["--param", "leg=a:b:c"], ["--param", "leg=nan"], ["--param", "wingspan=3"],
    ["--param", "leg"], ["--param", "cycles=0"], ["--param", "cycles=1.5"], ["--param", "terrain=lava"],
    ["--param", "leg=1:500000:1"], ["--param", "leg=100", "--param", "leg_length=110"], ["--seed", "-1"],
    ["--seeds", "0"], ["--workers", "0"], ["--measure", "outcome"], ["--plot", "out.svg"],
    ["--plot", "/nonexistent/x.png", "--param", "leg=100,110"], ["--param", "leg=100", "--plot", "x.png"],
    ["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], ["--param", "battery-voltage=3.7,7.4"]])
def test_bad_input_is_one_red_line_before_anything_runs(args, monkeypatch):
    monkeypatch.setattr(sweeps, "run", lambda *a, **k: pytest.fail("the sweep ran"))
    one_line(runner.invoke(app, [*WALK, *args]))


def test_a_folder_of_other_rows_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    assert "not a sweep's" in one_line(runner.invoke(app, [*WALK, "--out", str(tmp_path)]))
    walk = tmp_path / "walk.parquet"
    sweeps.Store(walk, "walk")
    assert "holds a walk sweep" in one_line(runner.invoke(app, ["sweep", "climb", "--out", str(walk)]))


def test_an_all_invalid_grid_says_so_and_exits_non_zero(tmp_path):
    result = runner.invoke(app, [*WALK, "--param", "leg=20,25", "--out", str(tmp_path / "r.parquet")])
    assert result.exit_code == 2 and "every one of the 2 points is an invalid design" in result.output
    held = json.loads((tmp_path / "r.parquet" / sweeps.store.MANIFEST).read_text())["conditions"]  # the default's
    assert len(sweeps.Store(tmp_path / "r.parquet", "walk", held).keys()) == 2  # the reasons are rows all the same


def test_an_unreachable_scheduler_is_one_line(monkeypatch):
    monkeypatch.setattr(sweeps.engines, "CONNECT_S", 1.0)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = one_line(runner.invoke(app, [*WALK, "--param", "leg=110", "--scheduler", f"127.0.0.1:{port}"]))
    assert f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in out


@pytest.fixture
def http_port():
    """A real HTTP server on a free loopback port (the mistake: a dashboard's or any web server's address)."""
    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args):  # the server's own log is not the CLI's output
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield server.server_address[1]
    server.shutdown()
    server.server_close()


def test_an_http_server_for_a_scheduler_is_one_line_within_10_s(http_port):
    start = time.monotonic()
    out = one_line(runner.invoke(app, [*WALK, "--param", "leg=110", "--scheduler", f"tcp://127.0.0.1:{http_port}"]))
    assert time.monotonic() - start < 10
    assert f"tcp://127.0.0.1:{http_port}: something listens there, but not a Dask scheduler" in out


def test_a_garbage_reply_is_one_line_not_an_exabyte_allocation():
    with socket.socket() as listener:  # answers every connection with bytes that are not Dask's framing
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        port = listener.getsockname()[1]

        def answer():
            try:
                while True:
                    with listener.accept()[0] as conn:
                        conn.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n" * 4)
            except OSError:  # the listener closed: the test is over
                pass

        threading.Thread(target=answer, daemon=True).start()
        out = one_line(runner.invoke(app, [*WALK, "--param", "leg=110", "--scheduler", f"127.0.0.1:{port}"]))
    assert "its reply is not Dask's" in out and "EiB" not in out


def test_the_summary_counts_the_runs_and_a_rerun_reuses_them(tmp_path):
    args = [*WALK, "--param", "leg=110,120", "--seeds", "2", "--workers", "1", "--out", str(tmp_path / "r.parquet")]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    assert "leg (mm)" in first.output and "4 ran now, 0 already in" in first.output
    assert "0 ran now, 4 already in" in runner.invoke(app, args).output


def test_climb_gives_json_rows_and_a_figure_beside_eq_3(tmp_path):
    figure = tmp_path / "climb.png"
    result = runner.invoke(app, ["sweep", "climb", "--model", "S", "--param", "leg=130,143.5", "--param", "scan=20",
                                 "--param", "resolution=10", "--workers", "1", "--json", "--plot", str(figure)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    rows = {round(r["leg_length"], 4): r for r in data["rows"]}
    assert data["experiment"] == "climb" and data["ran"] == 2 and set(rows) == {0.13, 0.1435}
    assert rows[0.1435]["model_h_m"] == pytest.approx(climbing_height(MODEL_S))
    assert all(r["status"] == "ok" and r["climb_height_m"] > 0.03 and r["runs"] >= 2 for r in rows.values())
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gap_sweeps_the_width_in_mm_and_rows_say_which_widths_are_crossed():
    result = runner.invoke(app, ["sweep", "gap", "--param", "width=180,220", "--workers", "1", "--json"])
    assert result.exit_code == 0, result.output
    rows = {round(r["width_m"], 3): r for r in json.loads(result.stdout)["rows"]}
    assert set(rows) == {0.18, 0.22} and all(r["placement_m"] == 0.02 for r in rows.values())
    assert rows[0.18]["crossed"] == 1.0 and rows[0.22]["crossed"] == 0.0  # the bridge has 30 mm left at 220
    assert rows[0.22]["outcome"].startswith("failed")


def test_terrain_sweeps_the_way_of_moving_and_rows_carry_the_trials_verdict():
    result = runner.invoke(app, ["sweep", "terrain", "--param", "surface=grass", "--param", "mode=flip,drive",
                                 "--param", "distance=300", "--workers", "1", "--json"])
    assert result.exit_code == 0, result.output
    rows = {r["mode"]: r for r in json.loads(result.stdout)["rows"]}
    assert set(rows) == {"flip", "drive"} and all(r["line_m"] == 0.3 for r in rows.values())
    assert rows["flip"]["success"] == 1.0 and rows["flip"]["speed_bl_per_s"] > 3 * rows["drive"]["speed_bl_per_s"]


def test_tables_piped_are_not_cut_at_80_columns(tmp_path, monkeypatch):
    monkeypatch.delenv("COLUMNS", raising=False)  # the runner's stdout is not a terminal, as `| less` or a file
    result = runner.invoke(app, [*WALK, "--param", "leg=130,140", "--param", "offset=20,25", "--workers", "1",
                                 "--out", str(tmp_path / "r.parquet")])
    assert result.exit_code == 0, result.output
    header = next(line for line in result.stdout.splitlines() if "leg (mm)" in line)
    assert "offset (mm)" in header and "flip-walking speed (BL/s)" in header and "invalid / first failure" in header
    assert len(header) > 80 and "…" not in result.stdout.split("failure")[0]
