"""The terrain trials (experiments.terrain, `run terrain | course`): the pass line, flip against drive, snow
with and without the contact plate, and the CLI's JSON and errors. Short lines keep each run under a second."""

import json

import pytest
from typer.testing import CliRunner

from flipwalker import protocol
from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, PLATE_MASS, with_plate
from flipwalker.experiments import terrain
from flipwalker.sim.model import compile_model, robot_xml
from flipwalker.sim.terrain import SNOW_DEPTH, terrain_xml

runner = CliRunner()


def _same(a, b):
    da, db = a.as_dict(), b.as_dict()
    da.pop("wall_seconds"), db.pop("wall_seconds")
    return da == db


def test_a_trial_is_the_same_for_a_seed_and_the_stones_follow_it():
    first = terrain.run_terrain(MODEL_L, "rocks", seed=3, distance=0.6)
    assert _same(first, terrain.run_terrain(MODEL_L, "rocks", seed=3, distance=0.6))
    assert terrain_xml("rocks", 3) != terrain_xml("rocks", 4)


def test_the_stones_run_past_the_line_with_the_whole_robot_beyond_it():
    import re

    for kind in ("rocks", "marble"):
        xs = [float(x) for x in re.findall(r'name="stone\d+" type="sphere" pos="([-\d.]+)', terrain_xml(kind, 0))]
        assert max(xs) > 2.6 and min(xs) < 0.3  # the rear end starts near -0.4 m: its line lies near 1.6 m


def test_flipping_passes_a_short_line_on_grass_in_time():
    r = terrain.run_terrain(MODEL_L, "grass", "flip", distance=0.6)
    assert r.success and r.outcome == protocol.DONE and r.flips_failed == 0
    assert r.limit_s == pytest.approx(2 * 0.6 / (0.2 * MODEL_L.segment_length))  # twice the paper's 0.2 BL/s
    assert 0 < r.time_to_line_s < r.limit_s and r.advance_m >= 0.6 and r.energy_j > 0
    assert r.cost_of_transport == pytest.approx(r.energy_j / (MODEL_L.mass * 9.81 * r.advance_m), rel=1e-3)


def test_the_wheels_that_cross_the_floor_stick_on_the_rocks():
    floor = terrain.to_line(MODEL_L, "floor", terrain.drive, distance=0.6)
    assert floor.success and floor.wheel_contact > 0.9
    rocks = terrain.run_terrain(MODEL_L, "rocks", "drive", distance=2.0)
    assert not rocks.success and rocks.outcome.startswith("failed: stuck") and rocks.advance_m < 1.0
    assert rocks.wheel_contact < 0.7  # the shell rests on stones, the 3 mm the wheels reach below it hang free


def test_the_plate_keeps_the_legs_on_the_snow_and_the_flips_going():
    bare = terrain.run_terrain(MODEL_L, "snow", "flip", distance=0.6)
    plate = terrain.run_terrain(MODEL_L, "snow", "flip", distance=0.6, plate=True)
    assert not bare.success and "flip failed" in bare.outcome
    assert bare.tip_depth_m == pytest.approx(SNOW_DEPTH, abs=0.01)  # the tips sank to the frozen ground
    assert plate.success and plate.tip_depth_m < 0.02 and plate.flips_failed == 0
    assert not terrain.run_terrain(MODEL_L, "snow", "drive", distance=0.6, plate=True).success  # tyres still sink
    shallow = terrain.run_terrain(MODEL_L, "snow", "flip", distance=0.6, snow_depth=0.06)
    assert shallow.success and shallow.terrain == "snow 60 mm"  # bare legs that reach the ground push on it


def test_the_plate_is_a_design_option_that_leaves_the_plain_robot_alone():
    assert "sheet" not in robot_xml(MODEL_L) and robot_xml(MODEL_L) == robot_xml(MODEL_L.with_(plate=False))
    fitted = with_plate(MODEL_L)
    assert fitted.plate and fitted.mass == pytest.approx(MODEL_L.mass + 2 * PLATE_MASS)
    for design in (MODEL_L, fitted):  # the compiled bodies weigh what the Design says, plates included
        assert compile_model(design).body_mass.sum() == pytest.approx(design.mass)


def test_the_course_is_flip_walked_end_to_end_and_not_driven():
    flip = terrain.run_course(MODEL_L, terrain.flip)
    assert flip.success and flip.terrain == "course" and flip.line_m > 3.0
    drive = terrain.run_course(MODEL_L, terrain.drive)
    assert not drive.success and drive.mode == "drive"


def test_run_terrain_prints_json_with_the_trial_figures():
    result = runner.invoke(app, ["run", "terrain", "--surface", "marble", "--seeds", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["summary"]["runs"] == 2 and [r["seed"] for r in data["runs"]] == [0, 1]
    for key in ("success", "time_to_line_s", "speed_bl_per_s", "energy_j", "cost_of_transport", "line_m",
                "limit_s", "tip_depth_m", "wheel_contact", "outcome"):
        assert key in data["runs"][0]
    assert {"successes", "mean_speed_bl_per_s", "mean_energy_j", "mean_cost_of_transport"} <= data["summary"].keys()


@pytest.mark.parametrize("args, message", [
    (["run", "terrain", "--surface", "ice"], "--surface 'ice': allowed grass, rocks, marble, snow"),
    (["run", "course", "--mode", "hop"], "--mode 'hop': allowed flip, drive"),
    (["run", "terrain", "--seeds", "2", "--video", "x.mp4"], "--seeds: record one run at a time"),
    (["run", "terrain", "--snow-depth", "50"], "--snow-depth: the grass has no snow"),
    (["run", "terrain", "--surface", "snow", "--snow-depth", "400"], "--snow-depth 400 mm: allowed above 0 up to 300 mm")])
def test_bad_trial_options_are_one_line(args, message):
    result = runner.invoke(app, args)
    assert result.exit_code == 2 and message in result.output and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1
