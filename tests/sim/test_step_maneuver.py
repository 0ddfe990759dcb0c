"""climb_step in the twin: from far, from the face itself, at a wall it cannot climb, from seeded random
approaches, and `flipwalker run step` around it."""

import json

from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.experiments import run_step
from flipwalker.experiments.step import random_approach, step_from_anywhere

runner = CliRunner()


def test_climb_step_finds_the_face_backs_off_and_climbs_from_far_away():
    r = run_step(MODEL_L, height=0.06, approach=0.4, maneuver=True)
    assert r.climbed and r.outcome == "done" and r.how == "climb_step", r
    names = [p[0] for p in r.phases]
    assert names[:2] == ["find the face", "back off to the start"] and names[2].startswith("climb: flip")
    found = r.phases[0]
    assert found[3] == "sensed" and 1.0 < found[2] < 2.5  # 0.4 m at about 0.28 m/s, from rest


def test_climb_step_from_against_the_face_finds_it_at_once():
    r = run_step(MODEL_S, height=0.05, approach=0.0, maneuver=True)
    assert r.climbed, r
    assert r.phases[0][3] == "sensed" and r.phases[0][2] < 0.6  # never got going: stalled once settled


def test_at_a_wall_too_high_the_maneuver_fails_with_the_flips_reason():
    r = run_step(MODEL_L, height=0.2, approach=0.3, maneuver=True)
    assert not r.climbed and r.outcome.startswith("failed: flip failed"), r
    assert r.phases[0][3] == "sensed"  # it found the face; the climb is what fails


def test_random_approaches_are_seeded_and_the_tries_at_one_height_repeat_exactly():
    assert [round(random_approach(s), 3) for s in range(3)] == [0.1, 0.579, 0.463]
    first, again = step_from_anywhere(MODEL_L, 0.07, range(2)), step_from_anywhere(MODEL_L, 0.07, range(2))
    assert first.as_dict() == again.as_dict()
    assert first.climbed and first.successes == 2 and first.approaches_m == [random_approach(0), random_approach(1)]


def test_run_step_reports_random_approaches_as_json_and_a_bad_approach_in_one_line():
    result = runner.invoke(app, ["run", "step", "--height", "60", "--seeds", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["climbed"] and data["successes"] == 2 and len(data["runs"]) == 2
    assert data["runs"][0]["phases"][0][0] == "find the face" and data["model_h_m"] > 0.07
    bad = runner.invoke(app, ["run", "step", "--approach", "near"])
    assert bad.exit_code == 2 and bad.output.strip().splitlines() == [
        "error: --approach 'near': a distance in mm, or 'random'"], bad.output


def test_a_step_too_low_to_stall_the_wheels_is_sensed_where_they_spin_free_and_climbed_from_the_stack():
    # 10 mm: the shell's nose rides onto the corner and unloads the wheels (Traction: spinning free); the
    # robot stacks first and backs off with that weight on its wheels, and the flips' reckoning ends the
    # climb (a 10 mm step tilts a segment under 3 degrees)
    for design in (MODEL_L, MODEL_S):
        tries = step_from_anywhere(design, 0.010)
        assert tries.climbed and tries.successes >= 4, (design.name, tries.runs)
        ran = next(r for r in tries.runs if r["climbed"])
        assert [p[0] for p in ran["phases"]][:4] == ["find the face", "climb: flip 1", "back off to the start",
                                                     "climb: flip 2"], ran["phases"]


def test_a_step_that_stalls_the_wheels_but_barely_tilts_a_segment_is_climbed_by_the_flips_reckoning():
    for design in (MODEL_L, MODEL_S):
        tries = step_from_anywhere(design, 0.016)
        assert tries.climbed and tries.successes >= 4, (design.name, tries.runs)


def test_the_step_search_starts_at_10_mm_lists_every_height_it_tried_and_finds_a_height(tmp_path):
    from flipwalker.experiments.step import highest_step_from_anywhere

    found = highest_step_from_anywhere(MODEL_S, seeds=range(2), scan=0.03, resolution=0.01)
    heights = [row["height_m"] for row in found["scan"]]
    assert heights[0] == 0.01 and heights == sorted(heights) and found["height_m"] is not None
    assert all(row["successes"] <= 2 for row in found["scan"])
    assert found["failed_height_m"] > found["height_m"]
