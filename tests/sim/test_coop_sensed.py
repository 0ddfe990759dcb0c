"""`run coop --sensed`: the planner finds the face and the stage's height itself (experiments.coop_sensing)."""

import json

from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.experiments import coop_sensing

runner = CliRunner()
HEIGHT_TOLERANCE_M = 0.025  # the climber's chained IMU height, drawn robots seeds 0-4: -9 to +15 mm at 60-80 mm
DISTANCE_TOLERANCE_M = 0.03  # the face read off the cell current, seeds 0-4: the assistant +0..+11 mm, the climber -3..+19


def test_two_drawn_robots_climb_a_stage_whose_height_nobody_told_them():
    # the datasheet twin, whose drawn robots the tolerances above were measured on; the shipped profile's
    # climber gets up too (sensed 59 mm, the faces 13 and 37 mm off), but its assistant, alone, fails 70 mm
    # as the paper's robot fails 80 (docs/coop-sensed.md)
    result = runner.invoke(app, ["run", "--calibration", "datasheet", "coop", "--obstacle", "stage", "--height", "70",
                                 "--sensed", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["sensed"] and data["success"] and data["assistant_up"], data["phases"]
    assert data["height_m"] == 0.07 and abs(data["sensed_height_m"] - 0.07) <= HEIGHT_TOLERANCE_M
    assert data["height_error_m"] == data["sensed_height_m"] - data["height_m"]
    for sensed, true in zip(data["sensed_ahead_m"], data["true_ahead_m"]):
        assert abs(sensed - true) <= DISTANCE_TOLERANCE_M, (data["sensed_ahead_m"], data["true_ahead_m"])
    assert data["phases"][0][1].startswith("drive until the wheels stall") and data["lowest_failed"] is None


def test_the_contact_is_where_the_current_climbs_back():
    # the peak, a fall as the motor speeds up (to the running share: full speed), then the stall's climb
    trace = [(0.0, 4.0), (0.05, 4.0), (0.1, 3.0), (0.2, 2.4), (0.3, 2.4), (0.4, 3.8), (0.5, 4.0)]
    metres = coop_sensing.driven(trace, 0.1, 0.28)
    full = 0.28 * (0.1 + 0.1)  # 0.2-0.3 s at full speed (2.4 A = 0.6 of the peak)...
    assert full < metres < full + 0.28 * 0.1  # ...and part speed before, none after the contact at 0.3 s


def test_sensed_refuses_the_frame_in_one_line():
    result = runner.invoke(app, ["run", "coop", "--obstacle", "frame", "--sensed"])
    assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1, result.output
