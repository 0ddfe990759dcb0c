"""The travel maneuver in the twin: wheels where they carry the robot, a flip-walking cycle where the cell
current says they do not, and the courses it is measured on."""

from flipwalker import protocol
from flipwalker.experiments import Run
from flipwalker.experiments import terrain as trials


def travel(terrain, distance, seed=0):
    run = Run(terrain=terrain, seed=seed)
    x0 = run.twin.centroid()[0]
    outcome = run.command({"cmd": "travel", "distance": distance}, timeout=120.0)
    return outcome, run.sequencer.timeline.phases, run.twin.centroid()[0] - x0


def test_on_the_floor_it_only_drives_and_goes_about_as_far_as_asked():
    outcome, phases, moved = travel("floor", 1.0)
    assert outcome == protocol.DONE and [p[0] for p in phases] == ["drive"], phases
    assert 0.9 < moved < 1.3, moved  # dead reckoning at drive_speed: it does not count the ticks it doubts


def test_on_grass_the_wheels_drag_so_it_flip_walks():
    outcome, phases, moved = travel("grass", 0.5)
    assert outcome == protocol.DONE, phases
    assert phases[0][0] == "drive" and phases[0][3] == "dragging" and phases[0][2] < 1.0, phases
    assert phases[1][0] == "flip-walk a cycle (wheels dragging)" and moved > 0.4


def test_across_a_metre_of_rocks_it_drives_the_floor_and_flips_the_stones():
    r = trials.run_course(move=trials.travel, seed=0, layout="patchy")
    assert r.success and r.outcome == protocol.DONE and r.flips_ok >= 4, r
    assert 0.5 < r.wheel_contact < 0.95  # the wheels bore part of the way, not all of it
    drive = trials.run_course(move=trials.drive, seed=0, layout="patchy")
    assert not drive.success and drive.outcome.startswith("failed: stuck"), drive
