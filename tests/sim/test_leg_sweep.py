"""A profile that names leg_rate (sim.profile.GAIT) runs every Sequencer over its twin with the legs swept
(gait.sweep), and operator_pause_s sets the paper's operator (experiments.operator.paper_pause): real physics."""

import math

import pytest

from flipwalker.design.params import MODEL_L
from flipwalker.experiments.harness import Conditions, Run, under
from flipwalker.experiments.operator import PAUSE_S, paper_pause
from flipwalker.gait.settings import settings_for
from flipwalker.sim import profile

SWEPT = {"leg_rate": math.radians(90)}


def leg_seconds(run):
    t0 = run.twin.now()
    assert run.command({"cmd": "leg", "segment": "b", "angle": 90}, 5.0) == "done"
    assert math.degrees(run.twin.leg_angle("b")) == pytest.approx(90, abs=3)
    return run.twin.now() - t0


def test_a_swept_profile_turns_the_twins_legs_at_its_rate():
    fast = leg_seconds(Run(MODEL_L))
    with under(Conditions(profile=SWEPT)):
        run = Run(MODEL_L)
        assert run.sequencer.settings["leg_rate"] == SWEPT["leg_rate"]
        swept = leg_seconds(run)
    assert fast < 0.4 and swept == pytest.approx(1.0, abs=0.15)  # the DS3225's own 400 deg/s, then 90 deg/s


def test_every_sequencer_over_a_profiles_twin_takes_its_gait():
    from flipwalker.experiments.coop import Crew, starts, obstacle
    from flipwalker.server.runner import TwinRunner

    with under(Conditions(profile=SWEPT)):
        crew = Crew(MODEL_L, obstacle("stage", 0.08), 0, starts(MODEL_L))
    assert [s.settings["leg_rate"] for s in crew.sequencers] == [SWEPT["leg_rate"]] * 2
    served = TwinRunner.build(MODEL_L, profile={**profile.DATASHEET, **SWEPT})
    assert served.controller.sequencer.settings["leg_rate"] == SWEPT["leg_rate"]
    assert TwinRunner.build(MODEL_L).controller.sequencer.settings["leg_rate"] is None
    plain = settings_for(MODEL_L)  # a profile naming no gait setting adds none
    assert profile.sequencer_settings(MODEL_L, None) == plain == profile.sequencer_settings(MODEL_L, profile.DATASHEET)


def test_the_operators_pause_is_the_profiles_where_it_names_one():
    assert paper_pause(None) == PAUSE_S and paper_pause(dict(profile.DATASHEET)) == PAUSE_S
    assert paper_pause({"operator_pause_s": 0.0}) == 0.0
    for bad, message in (({"leg_rate": 0.5}, "allowed 1 to 7"), ({"operator_pause_s": 3.0}, "allowed 0 to 2.5")):
        with pytest.raises(ValueError, match=message):
            profile.check(bad)
