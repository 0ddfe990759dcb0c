"""sim.profile: a calibration profile moves the mean robot inside documented ranges; the datasheet one changes
nothing; `run --calibration` takes a file or a shipped name and refuses anything else in one line."""

import json
import os
import subprocess
import sys
from importlib.resources import files

import pytest
from typer.testing import CliRunner

from flipwalker.cli import app
from flipwalker.design.params import MODEL_L, MODEL_S
from flipwalker.sim import Twin, model, profile
from flipwalker.sim.contacts import LEGS_A, WHEELS

runner = CliRunner()


def test_the_datasheet_profile_is_the_datasheet_twin_bit_for_bit():
    plain, datasheet = Twin(MODEL_L, seed=3), Twin(MODEL_L, seed=3, profile=profile.load("datasheet"))
    for twin in (plain, datasheet):
        twin.set_leg("b", 1.0)
        twin.advance(0.5)
    assert plain.data.qpos.tolist() == datasheet.data.qpos.tolist() and plain.power.energy == datasheet.power.energy


def test_a_profile_runs_only_at_the_physics_step_it_was_fitted_at():
    """A fit holds at its step's integrator (benchmarks/convergence.py: the climbs 20 % apart between 5 and 1 ms):
    the shipped `paper` says the twin's 5 ms, `paper-1ms` (refitted at the converged 1 ms) refuses the 5 ms twin
    in one line and runs where FLIPWALKER_PHYSICS_STEP says 1 ms, in every process of the run."""
    folder = files("flipwalker").joinpath("calibrations")
    fitted_at = {name: json.loads(folder.joinpath(f"{name}.json").read_text())["physics_step_s"]
                 for name in ("paper", "paper-1ms")}
    assert fitted_at == {"paper": model.TIMESTEP, "paper-1ms": 0.001}
    with pytest.raises(ValueError, match="fitted at a 1 ms physics step, the twin steps at 5 ms: run it with "
                                         "FLIPWALKER_PHYSICS_STEP=0.001"):
        profile.load("paper-1ms")
    assert profile.load("paper-1ms", any_step=True)["leg_rate"] < profile.load("paper")["leg_rate"]
    code = ("from flipwalker.design.params import MODEL_L; from flipwalker.sim import model, profile; "
            "profile.load('paper-1ms'); print(model.compile_model(MODEL_L).opt.timestep)")
    at_1ms = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            env={**os.environ, model.STEP_VARIABLE: "0.001"})
    assert at_1ms.returncode == 0 and float(at_1ms.stdout) == 0.001, at_1ms.stderr[-2000:]
    bad = subprocess.run([sys.executable, "-c", "import flipwalker.sim.model"], capture_output=True, text=True,
                         env={**os.environ, model.STEP_VARIABLE: "0.003"})
    assert bad.returncode == 1 and "divides the 20 ms gait tick" in bad.stderr and "Traceback" not in bad.stderr
    done = runner.invoke(app, ["run", "--calibration", "paper-1ms", "flat"])
    assert done.exit_code == 2 and "FLIPWALKER_PHYSICS_STEP=0.001" in done.output and "Traceback" not in done.output


def test_each_factor_reaches_its_part_of_the_model():
    plain, moved = Twin(MODEL_L), Twin(MODEL_L, profile={"tyre_friction": 1.2, "leg_friction": 0.8,
                                                         "shell_friction": 0.6, "servo_torque": 0.8,
                                                         "wheel_torque": 0.5})
    m, n = plain.model, moved.model
    for g in range(m.ngeom):
        bits = int(m.geom_contype[g])
        if not bits or m.body_rootid[m.geom_bodyid[g]] != m.body("a").id:
            continue
        want = 1.2 if bits & WHEELS else 0.8 if bits & LEGS_A else None
        if want is not None:
            assert n.geom_friction[g, 0] == pytest.approx(want * m.geom_friction[g, 0])
    servo, wheel = m.actuator("servo_a").id, m.actuator("wheel_left").id
    assert n.actuator_forcerange[servo][1] == pytest.approx(0.8 * m.actuator_forcerange[servo][1])
    assert n.actuator_gainprm[wheel][0] == pytest.approx(0.5 * m.actuator_gainprm[wheel][0])
    assert n.actuator_biasprm[wheel][2] == pytest.approx(0.5 * m.actuator_biasprm[wheel][2])  # same no-load speed


def _tips_and_shafts(model):
    """{geom name: sliding friction} of segment a's legs."""
    return {model.geom(g).name: model.geom_friction[g, 0] for g in range(model.ngeom)
            if model.geom(g).name in ("a_tip_l", "a_tip_r", "a_leg_l", "a_leg_r")}


def test_the_tip_friction_exponent_takes_grip_from_a_smaller_tip_only():
    n = 2.0 / 3.0
    for design, factor in ((MODEL_S, 0.5 ** n), (MODEL_L, 1.0)):  # Model S's 3 mm tip, Model L's 6 mm one
        plain = _tips_and_shafts(Twin(design, profile={"leg_friction": 0.8}).model)
        tipped = _tips_and_shafts(Twin(design, profile={"leg_friction": 0.8, "tip_friction_exponent": n}).model)
        assert len(plain) == 4
        for name, mu in plain.items():
            assert tipped[name] == pytest.approx(mu * (factor if "_tip_" in name else 1.0), rel=1e-12)
    with pytest.raises(ValueError, match="allowed 0 to 0.666667"):
        profile.check({"tip_friction_exponent": 1.0})


@pytest.mark.parametrize("bad, message", [({"servo_speed": 2.0}, "allowed 0.8 to 1.05"),
                                          ({"warp": 1.0}, "unknown calibration factor warp"),
                                          ({"wheel_speed": True}, "allowed")])
def test_a_profile_out_of_its_ranges_is_refused(bad, message):
    with pytest.raises(ValueError, match=message):
        profile.check(bad)


def test_run_calibration_drives_the_profiles_robot_and_refuses_bad_files(tmp_path):
    weak = tmp_path / "weak.json"
    weak.write_text(json.dumps({"factors": {"wheel_torque": 0.6}}))
    speeds = []
    for args in (["--nominal"], ["--nominal", "--calibration", str(weak)]):
        result = runner.invoke(app, ["run", *args, "flat", "--mode", "drive", "--distance", "1000", "--json"])
        assert result.exit_code == 0, result.output
        speeds.append(json.loads(result.output)["speed_bl_per_s"])
    assert speeds[1] < 0.95 * speeds[0]  # weaker motors drag the shell slower
    (tmp_path / "broken.json").write_text("{")
    (tmp_path / "wild.json").write_text(json.dumps({"factors": {"servo_torque": 9}}))
    for spec, message in (("nowhere", "no calibration 'nowhere'"), (str(tmp_path / "broken.json"), "not a profile JSON"),
                          (str(tmp_path / "wild.json"), "allowed 0.75 to 1.1")):
        result = runner.invoke(app, ["run", "--calibration", spec, "flat"])
        assert result.exit_code == 2 and message in result.output and "Traceback" not in result.output


def test_the_env_and_the_served_twin_take_a_profile():
    from flipwalker.envs import FlipWalkerEnv
    from flipwalker.server.runner import TwinRunner

    env = FlipWalkerEnv(calibration={"servo_torque": 0.8})
    env.reset(seed=1, options={"model": "S"})  # a new robot keeps the profile
    servo = env.twin.model.actuator("servo_a").id
    assert env.twin.model.actuator_forcerange[servo][1] == pytest.approx(0.8 * MODEL_S.servo_stall_torque)
    with pytest.raises(ValueError, match="allowed 0.75 to 1.1"):
        FlipWalkerEnv(calibration={"servo_torque": 0.1})
    served = TwinRunner.build(MODEL_L, profile=profile.load("paper"))
    assert served.twin.model.actuator_forcerange[servo][1] == pytest.approx(
        profile.load("paper")["servo_torque"] * MODEL_L.servo_stall_torque)
    for args, message in ((["--calibration", "nowhere"], "no calibration 'nowhere'"),
                          (["--robot", "http://127.0.0.1:9", "--calibration", "paper"], "a real robot (--robot) is its own")):
        result = runner.invoke(app, ["serve", "--port", "0", *args])
        assert result.exit_code == 2 and message in result.output and "Traceback" not in result.output


def test_paper_targets_measures_the_runs_profile_unless_a_factor_is_given():
    def drive(*args):
        result = runner.invoke(app, ["run", "--nominal", *args, "--json"])
        assert result.exit_code == 0, result.output
        return json.loads(result.output)["runs"][0]["drive_l_bl_s"]

    paper = drive("--calibration", "paper", "paper_targets")
    named = [arg for k, v in profile.load("paper").items() for arg in ("--" + k.replace("_", "-"), repr(v))]
    assert drive("paper_targets", *named) == paper  # the profile is its factors, given one by one
    assert drive("--calibration", "paper", "paper_targets", "--wheel-speed", "1.0", "--wheel-torque", "1.0") > paper


def test_a_lower_stall_current_is_more_torque_per_amp_and_moves_nothing():
    """wheel_stall_current 0.6 (0.9 A at 6 V): the same torque-speed line (the drive moves as before) for 0.6
    of the current per torque, so a drive draws less; the datasheet's factor is the datasheet twin's."""
    runs = {}
    for factor in (1.0, 0.6):
        twin = Twin(MODEL_L, seed=0, profile={"wheel_stall_current": factor})
        twin.advance(0.5)
        start = twin.power.energy
        twin.set_wheels(1.0, 1.0)
        twin.advance(2.0)
        runs[factor] = (twin.power.energy - start - MODEL_L.idle_power * 2.0, twin.data.qpos.tolist())
    (level, pose), (less, same_pose) = runs[1.0], runs[0.6]
    assert same_pose == pose
    assert 0.55 * level < less < 0.8 * level  # its torque's current x 0.6, its no-load current kept
