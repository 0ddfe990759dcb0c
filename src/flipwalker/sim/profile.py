"""A calibration profile: what the datasheets do not pin down about the robot, as factors on the datasheet
twin, each bounded by the range that physics and the parts' datasheets allow (docs/calibration.md).

A trial (sim.trials) is one robot of a build, drawn around the mean; a profile moves the mean itself: the
servos' speed and torque at the rail they get, the frictions of the shell, legs and tyres on the ground,
the TT motors' speed and torque (FACTORS), and it may switch on a mechanism the datasheet twin lacks by
naming its parameters in SI (MECHANISMS; sim.model reads the structural ones, sim.body the electrical
ones). `flipwalker calibrate` fits one to measurements and writes it as JSON; `--calibration FILE|NAME`
runs on it. DATASHEET is every factor 1 and no mechanism: today's twin, bit for bit. DEFAULT is the shipped
fit the CLI, the server and the env build the presets on unless told otherwise: it predicts the prototype's
figures where the datasheet twin predicts itself (docs/calibration.md).
"""

from dataclasses import dataclass

from flipwalker.sim.contacts import LEGS_A, LEGS_B, WHEELS

TIP_REFERENCE = 0.006  # m, the tip radius whose friction leg_friction is: Model L's (tip_friction_exponent)
DEFAULT = "paper"  # the profile a robot is built on when none is named; "datasheet" names today's twin
SPHERE = 2  # mujoco.mjtGeom.mjGEOM_SPHERE, a leg tip's shape (this module stays free of MuJoCo)


@dataclass(frozen=True)
class Factor:
    """One factor on the datasheet twin, allowed in [low, high]; why that range."""

    name: str
    low: float
    high: float
    source: str


FACTORS = (
    Factor("servo_speed", 0.80, 1.05, "DS3225's no-load speed: 0.15 s/60 deg at 4.8 V (the twin's 6.98 rad/s), "
           "0.13 at 6.8 V, on a 5 V boost rail that sags under a push; units of a batch +-5 %"),
    Factor("servo_torque", 0.75, 1.10, "DS3225's stall torque: 21 kg cm at 4.8 V (the twin's 2.06 N m), 25 at "
           "6.8 V; a sagging rail and unit spread take it to three quarters"),
    Factor("shell_friction", 0.57, 1.43, "PLA shell on the sealed epoxy floor: dry polymer pairs give 0.2-0.5 "
           "(the twin's 0.35)"),
    Factor("leg_friction", 0.67, 1.33, "printed carbon-fibre PLA leg tips: 0.4-0.8 on the floor (the twin's 0.6)"),
    Factor("tyre_friction", 0.67, 1.33, "TPU/rubber tyres on epoxy: 0.6-1.2 (the twin's 0.9)"),
    Factor("wheel_speed", 0.80, 1.10, "yellow TT 1:48 motors: sellers quote 160-220 rpm at 6 V (the twin's 200)"),
    Factor("wheel_torque", 0.50, 1.05, "yellow TT motors' stall torque: datasheets give 0.4-0.8 kg cm at 6 V "
           "(the twin's 0.8; docs/paper-errata.md)"),
    Factor("wheel_stall_current", 0.40, 1.87, "the TT motors' current per torque, as their stall current at 6 V: "
           "0.6 A (zbotic's 1:48 table) to 2.8 A (DFRobot FIT0016, the same 130 motor behind 1:120), the twin's "
           "1.5 A; their torque-speed line stays (wheel_torque, wheel_speed), so it moves the current only "
           "(sim.power)"),
)
DATASHEET = {f.name: 1.0 for f in FACTORS}
MECHANISMS = (  # mechanisms the datasheet twin lacks: a parameter in SI, absent (the datasheet twin) = off;
    # each range's derivation and source: docs/mechanisms.md
    Factor("boost_switch_limit_a", 1.5, 4.0, "A, the 5 V boost's switch current limit (sim.rail): the MT3608's 4 A "
           "(datasheet) down to 2 A modules and the smallest power-bank boosts"),
    Factor("servo_pwm_ratio", 0.1, 60.0, "the DS3225's motor-PWM period over its winding's L/R (sim.power."
           "pulse_share): a digital servo's bridge at about 300 Hz (3.3 ms) over a small DC motor's 0.05-0.5 ms "
           "gives 7-60; a 20 kHz bridge 0.1-1, the level current the datasheet twin assumes"),
    Factor("leg_stiffness", 1.5, 60.0, "N m/rad, one printed leg's flexure (sim.model): 3 E I / L, printed CF-PLA "
           "at 2.5-7 GPa, from the twin's round leg to the bar it draws"),
    Factor("leg_damping", 0.0, 0.006, "N m s/rad, that flexure's damping: PLA's loss factor 0.01-0.06"),
    Factor("ribbon_stiffness", 3e3, 3e5, "N/m, one cable of the ribbon joint (sim.ribbon): E A / l, a woven ribbon "
           "to a flat copper cable like the paper's cable 1"),
    Factor("ribbon_damping", 0.5, 100.0, "N s/m, one cable: the polymers' loss factor 0.02-0.2 over that range"),
    Factor("tip_friction_exponent", 0.0, 2.0 / 3.0, "n in a leg tip's friction mu (r / 6 mm)^n (sim.profile.apply): "
           "a polymer's friction is adhesion over the real contact area, a smooth tip's Hertz area (F r)^(2/3) gives "
           "2/3, a rough printed tip's asperities (area ~ load) 0; x 1 at Model L's tip, whose friction the fit set"),
    Factor("leg_rate", 1.0, 7.0, "rad/s the prototype's firmware swept its servo commands at (gait.sweep; the "
           "controller's, not the physics'): Fig. 5's flips take 1-2 s, the DS3225's own 7 rad/s a third of that"),
    Factor("operator_pause_s", 0.0, 2.5, "s, the operator's wait between commands in the paper's timed runs "
           "(experiments.operator.paper_pause): Fig. 5 reads 2 s (1.5-2.5 at whole seconds) between a drive and "
           "a flip; 0 where a walk's flips came without a wait (docs/mechanisms.md, the legs' sweep)"),
    Factor("drive_level", 0.2, 0.95, "a level drive's current over its starting peak on the robot (`flipwalker run "
           "drive_level`; the controller's: gait.wheels.Traction's shares scale with it): the datasheet twin "
           "0.58-0.63, 0.72-0.75 with the TT tables' lowest stall current, 0.48-0.50 with their highest"),
    Factor("drive_speed", 0.10, 0.40, "m/s a drive at full duty carries the robot on the level, b in tow (`flipwalker "
           "run drive_level`; the controller's: its dead reckoning of every drive, gait.odometry and the maneuvers): "
           "the datasheet twin 0.289 (L) / 0.303 (S), Table 1's 0.95 / 1.10 BL/s are 0.238 / 0.242"),
)
GAIT = ("leg_rate", "drive_level", "drive_speed")  # the mechanisms that are the controller's: gait settings the robot runs with


def mechanism(profile: dict | None, name: str):
    """The value of mechanism parameter `name` in `profile`, None where it is absent (the mechanism off)."""
    return None if not profile else profile.get(name)


def factor(profile: dict | None, name: str) -> float:
    """The value of factor `name` in `profile`, the datasheet's 1 where it is absent."""
    return DATASHEET[name] if not profile else profile.get(name, DATASHEET[name])


def sequencer_settings(design, profile: dict | None) -> dict:
    """What a Sequencer over `profile`'s twin of `design` runs with: gait.settings.settings_for(design), and over
    them the gait settings the profile says the prototype's firmware ran (GAIT, where it names them)."""
    from flipwalker.gait.settings import settings_for

    named = {name: mechanism(profile, name) for name in GAIT}
    return {**settings_for(design), **{name: v for name, v in named.items() if v is not None}}


def check(profile: dict) -> None:
    """Raise ValueError unless `profile` names only known factors and mechanism parameters, each a number
    within its range."""
    known = {f.name: f for f in FACTORS + MECHANISMS}
    unknown = sorted(set(profile) - set(known))
    if unknown:
        raise ValueError("unknown calibration factor %s; known: %s" % (", ".join(unknown), ", ".join(known)))
    for name, value in profile.items():
        f = known[name]
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and f.low - 1e-12 <= value <= f.high + 1e-12):
            raise ValueError(f"calibration {name} = {value!r}: allowed {f.low:g} to {f.high:g}")


def colliding_parts(model, prefix: str):
    """(geom id, "shell" | "leg" | "tyre") of every geom of the robot named `prefix` that collides."""
    root = model.body(prefix + "a").id  # the robot's root: every part of it has a as its root body
    for g in range(model.ngeom):
        bits = int(model.geom_contype[g])
        if model.body_rootid[model.geom_bodyid[g]] == root and (bits or model.geom_conaffinity[g]):
            yield g, "tyre" if bits & WHEELS else "leg" if bits & (LEGS_A | LEGS_B) else "shell"


def scale_servo(model, prefix: str, segment: str, torque: float, speed: float) -> None:
    """Segment `segment`'s servo `torque` times as strong and `speed` times as fast at no load."""
    servo = model.actuator(prefix + "servo_" + segment).id
    model.actuator_forcerange[servo] *= torque
    dof = model.jnt_dofadr[model.joint(prefix + segment + "_servo").id]
    model.dof_damping[dof] *= torque / speed  # no-load speed = stall torque / damping


def apply(model, prefix: str, profile: dict) -> None:
    """Build `profile` (factors by name; a missing one is 1) into the compiled `model` for the robot named
    `prefix`, before anything reads it. The caller runs mj_setConst after (sim.trials.build)."""
    check(profile)
    f = {**DATASHEET, **{k: v for k, v in profile.items() if k in DATASHEET}}
    tip = mechanism(profile, "tip_friction_exponent") or 0.0
    for g, part in colliding_parts(model, prefix):
        model.geom_friction[g, 0] *= f[part + "_friction"]
        if part == "leg" and tip and model.geom_type[g] == SPHERE:  # a tip, not the leg's shaft
            model.geom_friction[g, 0] *= (model.geom_size[g, 0] / TIP_REFERENCE) ** tip
    for s in "ab":
        scale_servo(model, prefix, s, f["servo_torque"], f["servo_speed"])
    for side in ("left", "right"):
        motor = model.actuator(prefix + "wheel_" + side).id
        model.actuator_gainprm[motor, 0] *= f["wheel_torque"]
        model.actuator_biasprm[motor, 2] *= f["wheel_torque"] / f["wheel_speed"]  # the back-EMF slope


def shipped() -> dict:
    """The named profiles that come with flipwalker: {name: path}; "datasheet" is every factor 1."""
    from importlib.resources import files

    folder = files("flipwalker").joinpath("calibrations")
    return {p.name[:-5]: p for p in folder.iterdir() if p.name.endswith(".json")} if folder.is_dir() else {}


def load(spec: str, any_step: bool = False) -> dict:
    """The factors of the profile `spec` names: "datasheet", a shipped name (shipped), or a JSON file that
    `flipwalker calibrate` wrote ({"factors": {...}, ...}). ValueError says what is wrong with it, or that the
    profile was fitted at another physics step than the twin's (`any_step`: take it anyway, to measure it there)."""
    import json
    from pathlib import Path

    if spec == "datasheet":
        return dict(DATASHEET)
    named = shipped()
    path = named.get(spec) or Path(spec)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"no calibration {spec!r}: neither a file nor one of datasheet, "
                         + ", ".join(sorted(named))) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"calibration {spec}: not a profile JSON ({e})") from None
    factors = data.get("factors") if isinstance(data, dict) else None
    if not isinstance(factors, dict):
        raise ValueError(f"calibration {spec}: no \"factors\" object")
    check(factors)
    if not any_step:
        _same_step(spec, data.get("physics_step_s"))
    return {**DATASHEET, **factors}


def _same_step(spec: str, fitted_at) -> None:
    """A profile fitted at one physics step fits that step's integrator (benchmarks/convergence.py: the climbs
    20 % apart between 5 and 1 ms): refuse to run it at another. A profile that names none is not checked."""
    from flipwalker.sim import model

    if fitted_at is not None and abs(float(fitted_at) - model.TIMESTEP) > 1e-12:
        raise ValueError(f"calibration {spec}: fitted at a {1e3 * float(fitted_at):g} ms physics step, the twin steps at "
                         f"{1e3 * model.TIMESTEP:g} ms: run it with {model.STEP_VARIABLE}={float(fitted_at):g}")
