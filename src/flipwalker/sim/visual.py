"""The robot's look: visual-only geoms that draw the real shape over the collision primitives of sim/model.py.

Every geom here is in VISUAL_GROUP (class "visual": contype = conaffinity = 0, density = 0), so it neither
touches anything nor adds mass: the physics is the collision geoms' alone (COLLISION_GROUP, hidden from
MuJoCo's default render; `collision_option` shows them instead). The shapes follow the Design's own
dimensions (segment length and width, the rounded ends' radius, leg length and tip, wheel radius and track),
so every design gets its own: a dark printed shell with rounded ends and a Jacob's-ladder cable wrapped
on each, a DS3225 servo case and its aluminium horn at each leg pivot, the carbon-fibre legs with a rounded
tip, the yellow TT gearmotors and wheels on segment a, and a camera housing round the onboard camera.
Proportions the paper does not give (servo case, horn, cables, motor box) are scaled from the segment
thickness t or the wheel radius, at the sizes of the parts named (DS3225: 40 x 20 x 40.5 mm at t = 32 mm).
"""

from __future__ import annotations

VISUAL_GROUP, COLLISION_GROUP = 2, 3  # MuJoCo Menagerie's: 0-2 drawn by default, 3-5 hidden

# name: rgba, specular, shininess (the robot's photo: a dark shell; yellow TT motors; a blue cable 1)
FINISHES = {
    "shell": ("0.2 0.21 0.24 1", 0.25, 0.3),  # 3D-printed PLA, graphite
    "plate": ("0.3 0.31 0.34 1", 0.45, 0.5),  # the laser-cut plate, satin
    "servo": ("0.05 0.05 0.06 1", 0.3, 0.4),  # DS3225 case
    "horn": ("0.75 0.76 0.79 1", 0.9, 0.8),  # aluminium servo horn
    "leg": ("0.08 0.08 0.09 1", 0.35, 0.3),  # carbon-fibre PLA
    "tip": ("0.9 0.42 0.1 1", 0.2, 0.2),  # rounded leg tip
    "tyre": ("0.06 0.06 0.06 1", 0.05, 0.1),  # rubber
    "motor": ("0.95 0.75 0.12 1", 0.35, 0.4),  # the yellow TT gearmotor and its wheel rim
    "cable": ("0.15 0.38 0.85 1", 0.3, 0.3),  # cable 1 (blue in the paper's Fig. 1)
    "camera": ("0.03 0.03 0.035 1", 0.5, 0.6),
    "lens": ("0.05 0.09 0.2 1", 1.0, 1.0),
    "polypropylene": ("0.92 0.92 0.88 0.85", 0.2, 0.3),  # the contact plate (Design.plate)
}
BAND = 0.0006  # m, how far a wrapped cable stands off its rounded end


def _f(*values: float) -> str:
    return " ".join("%.9g" % v for v in values)


def materials() -> str:
    """The <material>s of FINISHES, for the robot's <asset>."""
    return "\n    ".join(f'<material name="fw_{name}" rgba="{rgba}" specular="{_f(spec)}" shininess="{_f(shine)}"/>'
                         for name, (rgba, spec, shine) in FINISHES.items())


def defaults() -> str:
    """The "visual" default class and one child class per finish, inside the robot's "flipwalker" class."""
    finishes = "".join(f'\n        <default class="{name}_visual"><geom material="fw_{name}"/></default>'
                       for name in FINISHES)
    return (f'<default class="visual">\n        <geom group="{VISUAL_GROUP}" contype="0" conaffinity="0" density="0"/>'
            f"{finishes}\n      </default>")


def _geom(finish: str, shape: str) -> str:
    return f'<geom class="{finish}_visual" {shape}/>'


def _box(finish: str, pos, half) -> str:
    return _geom(finish, f'type="box" pos="{_f(*pos)}" size="{_f(*half)}"')


def _cylinder(finish: str, pos, radius: float, half: float, axis: str = "0 1 0") -> str:
    """A cylinder along `axis` (by default across the robot, y)."""
    return _geom(finish, f'type="cylinder" pos="{_f(*pos)}" zaxis="{axis}" size="{_f(radius, half)}"')


def segment(g) -> str:
    """A segment's shell, its rounded ends with a cable wrapped on each, and the servo case (segment frame,
    `g` a sim.model.Geometry)."""
    rho, t = g.end_radius, g.thickness
    parts = [_box("shell", (0, 0, -g.plate / 2), (g.e, g.core_half_width, rho - g.plate / 2)),
             _box("plate", (0, 0, rho - g.plate / 2), (g.e, g.width / 2, g.plate / 2))]
    for x in (g.e, -g.e):  # one cable drawn on each end: every cylinder costs the onboard camera ~1 %
        parts += [_cylinder("shell", (x, 0, 0), rho, g.width / 2),
                  _cylinder("cable", (x, 0, 0), rho + BAND, 0.05 * g.width)]
    case, shaft = 1.25 * t, 0.3125 * t  # DS3225 case length along the segment, its shaft from the case's end
    parts.append(_box("servo", (g.servo_x + shaft - case / 2, 0, 0),
                      (case / 2, g.core_half_width + 0.0005, 0.3125 * t)))
    return "\n        ".join(parts)


def legs(design, g) -> str:
    """The servo horns and the two legs with their tips (in the legs' body: pivot at the origin, folded
    toward -x)."""
    reach = design.leg_length - design.leg_tip_radius  # pivot to the tip's centre
    thick, tall = 0.85 * g.leg_radius, 1.4 * g.leg_radius  # half sizes of the leg's flat bar
    gap = g.leg_y - thick - (g.core_half_width + 0.0005)  # between the servo case and the leg
    horn = min(0.6 * g.end_radius, g.end_radius - g.plate - 0.001)
    parts = []
    for side in (1, -1):
        y = side * g.leg_y
        parts += [_cylinder("horn", (0, side * (g.leg_y - thick - gap / 2), 0), horn, 0.4 * gap),
                  _box("leg", (-reach / 2, y, 0), (reach / 2, thick, tall)),
                  _geom("tip", f'type="sphere" pos="{_f(-reach, y, 0)}" size="{_f(design.leg_tip_radius)}"')]
    return "\n          ".join(parts)


def wheel(design, width: float) -> str:
    """A TT wheel's rim and spokes over its tyre (in the wheel's body, axis y): the spokes show it turn."""
    rw = design.wheel_radius
    face = width / 2 + 0.0008
    parts = [_cylinder("tyre", (0, 0, 0), rw, width / 2), _cylinder("motor", (0, 0, 0), 0.62 * rw, face)]
    spoke, bar = 0.5 * rw, 0.05 * rw  # two crossed bars, axis-aligned: no rotation for mj_kinematics to apply
    parts += [_box("servo", (0, 0, 0), (spoke, face + 0.0002, bar)),
              _box("servo", (0, 0, 0), (bar, face + 0.0002, spoke))]
    return "\n          ".join(parts)


def wheeled(design, g, camera, width: float) -> str:
    """Segment a's TT gearmotors (between its side and each wheel) and the housing round the onboard camera
    at `camera` (x, y, z): each of its shapes encloses the camera, so from there every face is a back face,
    culled: the onboard view sees none of them."""
    rw = design.wheel_radius
    inner = design.wheel_track / 2 - width / 2 - 0.001
    parts = []
    if inner > g.width / 2:  # a track narrower than the segment leaves no room for them: wheels alone
        centre, half = (inner + g.width / 2) / 2, (inner - g.width / 2) / 2
        parts += [_box("motor", (g.wheel_x, y, g.wheel_z - 0.15 * rw), (0.6 * rw, half, 0.3 * rw))
                  for y in (centre, -centre)]
    x, _, z = camera
    rho = g.end_radius
    parts += [_box("camera", (x - 0.00075, 0, z), (0.00625, 0.3 * rho + 0.004, 0.3 * rho)),
              _cylinder("camera", (x + 0.00325, 0, z), 0.22 * rho, 0.00425, axis="1 0 0"),
              _cylinder("lens", (x + 0.0037, 0, z), 0.14 * rho, 0.0042, axis="1 0 0")]
    return "\n      ".join(parts)


def sheet(g, thickness: float) -> str:
    """The contact plate's look (Design.plate; in its body)."""
    return _box("polypropylene", (0, 0, 0), (g.e, g.width / 2, thickness / 2))


def collision_option(option=None):
    """A mujoco.MjvOption (or `option`, changed) that draws the collision geoms the physics uses instead of
    the visual ones: the shapes that touch, with their own colours (orange shells, dark legs and tyres)."""
    import mujoco

    option = mujoco.MjvOption() if option is None else option
    option.geomgroup[VISUAL_GROUP], option.geomgroup[COLLISION_GROUP] = 0, 1
    return option
