"""Terrains of the paper's trials as MJCF worldbody snippets; the seeded ones are reproducible from the seed.

The ground the robot starts on is always at z = 0 around the origin. The epoxy floor is the CoT trial's
surface (Section IV-C). Friction coefficients and softness are typical values (PLA and rubber on epoxy,
artificial grass, snow); the paper gives none.
"""

import math
import random
from dataclasses import dataclass

from flipwalker import paper
from flipwalker.sim.model import GROUND_CONTACT as GROUND

FLOOR_FRICTION = "0.3 0.005 0.0001"  # MuJoCo takes the larger of the two geoms' coefficients
SURFACES = {  # the flat grounds: friction and softness (solref/solimp) of each
    "floor": (FLOOR_FRICTION, ""),
    "grass": ("0.8 0.02 0.001", ' solref="0.02 1" solimp="0.8 0.95 0.01"'),
    "snow": ("0.15 0.005 0.0001", ' solref="0.05 1" solimp="0.5 0.9 0.02"'),
}


def surface(name):
    """(friction, softness attributes) of a flat ground; ValueError names the known ones."""
    if name not in SURFACES:
        raise ValueError("unknown surface %r; known: %s" % (name, ", ".join(sorted(SURFACES))))
    return SURFACES[name]


def _plane(z=0.0, ground="floor"):
    friction, soft = surface(ground)
    return ('<geom name="floor" type="plane" pos="0 0 %.4f" size="0 0 0.05" material="floor" '
            'friction="%s" %s condim="3"%s/>' % (z, friction, GROUND, soft))


def _box(name, pos, size, rgba="0.55 0.45 0.35 1", ground="floor"):
    friction, soft = surface(ground)
    return ('<geom name="%s" type="box" pos="%.4f %.4f %.4f" size="%.4f %.4f %.4f" rgba="%s" '
            'friction="%s" %s%s/>' % ((name,) + tuple(pos) + tuple(size) + (rgba, friction, GROUND, soft)))


def _stones(seed, radius, count, rgba):
    """A floor strewn with half-buried spheres ahead of the robot."""
    rng = random.Random(seed)
    out = [_plane()]
    for i in range(count):
        x, y = rng.uniform(0.15, 1.8), rng.uniform(-0.3, 0.3)
        r = radius * rng.uniform(0.6, 1.2)
        out.append('<geom name="stone%d" type="sphere" pos="%.4f %.4f %.4f" size="%.4f" rgba="%s" '
                   'friction="0.5 0.005 0.0001" %s/>' % (i, x, y, -0.4 * r, r, rgba, GROUND))
    return out


START_FRONT = 0.2  # m: where the robot's starting platform ends, ahead of its front end (at x = l/2 <= 0.125)


def _frame(beam=0.04, slot=0.03, depth=0.1):
    """A slotted wooden frame: beams across the path with open slots between (Section IV-B)."""
    out = [_plane(-depth), _box("deck", (START_FRONT - 0.5, 0, -depth / 2), (0.5, 0.4, depth / 2))]
    x, i = START_FRONT + slot, 0
    while x < 1.8:
        out.append(_box("beam%d" % i, (x + beam / 2, 0, -depth / 2), (beam / 2, 0.4, depth / 2)))
        x += beam + slot
        i += 1
    return out


@dataclass(frozen=True)
class Ledge:
    """The climbing trial's ground (Fig. 3(a)): the deck the robot starts on ends at x = `edge`, m; the
    floor lies `drop` m below it. A robot lying with its rear end at the edge lets its trailing segment
    hang down to the floor, which is where eq. (3)'s climbing flip starts."""

    drop: float
    edge: float
    ground: str = "floor"  # the deck's and the floor's surface (SURFACES)

    MAX_DROP = 0.3  # m: beyond a segment's length (0.25 m) nothing hangs down to the floor any more

    def __post_init__(self):
        if not (math.isfinite(self.drop) and 0.0 <= self.drop <= self.MAX_DROP):
            raise ValueError("ledge drop %r m: allowed 0 to %g m" % (self.drop, self.MAX_DROP))
        if not math.isfinite(self.edge):
            raise ValueError("ledge edge %r m: must be finite" % (self.edge,))
        surface(self.ground)

    def __str__(self):
        return "ledge %.1f mm" % (1e3 * self.drop)

    def geoms(self, seed=0):
        deck = _box("deck", (self.edge + 0.6, 0, -0.05), (0.6, 0.4, 0.05), ground=self.ground)
        return [_plane(-self.drop, self.ground), deck]


@dataclass(frozen=True)
class Gap:
    """Two platforms `depth` m above the floor with a gap `width` m wide between them, its near edge at x =
    `edge` m (paper Fig. 5: 180 mm, wider than the distance between the robot's wheels). 0.3 m deep: far
    more than any step the robot climbs, so a robot that falls in cannot walk out the other side."""

    width: float = paper.GAP.si
    edge: float = START_FRONT
    depth: float = 0.3

    MAX_WIDTH = 0.5  # m: two segments end to end

    def __post_init__(self):
        if not (math.isfinite(self.width) and 0.0 < self.width <= self.MAX_WIDTH):
            raise ValueError("gap width %r m: allowed above 0 up to %g m" % (self.width, self.MAX_WIDTH))
        if not (math.isfinite(self.edge) and math.isfinite(self.depth) and self.depth > 0):
            raise ValueError("gap edge %r m and depth %r m: must be finite, the depth above 0" % (self.edge, self.depth))

    def __str__(self):
        return "gap %.1f mm" % (1e3 * self.width)

    def geoms(self, seed=0):
        d = self.depth
        near = _box("near", (self.edge - 0.6, 0, -d / 2), (0.6, 0.4, d / 2))
        far = _box("far", (self.edge + self.width + 0.6, 0, -d / 2), (0.6, 0.4, d / 2))
        return [_plane(-d), near, far]


@dataclass(frozen=True)
class Step:
    """A step up from the floor: a block `height` m high whose face stands at x = `face` m and whose top
    runs `length` m on (the robot starts on the floor behind it, its leading segment's front at x = l/2)."""

    height: float
    face: float
    length: float = 0.6
    ground: str = "floor"  # the floor's and the step's surface (SURFACES)

    MAX_HEIGHT = 0.3  # m

    def __post_init__(self):
        if not (math.isfinite(self.height) and 0.0 < self.height <= self.MAX_HEIGHT):
            raise ValueError("step height %r m: allowed above 0 up to %g m" % (self.height, self.MAX_HEIGHT))
        if not (math.isfinite(self.face) and math.isfinite(self.length) and self.length > 0):
            raise ValueError("step face %r m and length %r m: must be finite, the length above 0"
                             % (self.face, self.length))
        surface(self.ground)

    def __str__(self):
        return "step %.1f mm" % (1e3 * self.height)

    def geoms(self, seed=0):
        h, half = self.height, self.length / 2
        return [_plane(0.0, self.ground),
                _box("step", (self.face + half, 0, h / 2), (half, 0.4, h / 2), ground=self.ground)]



@dataclass(frozen=True)
class SlottedFrame(Step):
    """The cooperative trial's wood frame (Fig. 8): a Step whose top is beams `beam` m wide across the path
    with open slots `slot` m wide between them down to the floor (the paper's frame is 138.7 mm high), its
    first beam's face at x = `face` m; the robots start on the floor before it."""

    beam: float = 0.04
    slot: float = 0.03

    def __post_init__(self):
        super().__post_init__()
        if not all(math.isfinite(v) and v > 0 for v in (self.beam, self.slot)):
            raise ValueError("frame beam %r m and slot %r m: must be finite and above 0" % (self.beam, self.slot))

    def __str__(self):
        return "slotted frame %.1f mm" % (1e3 * self.height)

    def geoms(self, seed=0):
        h, out, i = self.height, [_plane(0.0, self.ground)], 0
        while i * (self.beam + self.slot) + self.beam <= self.length + 1e-9:
            x = self.face + i * (self.beam + self.slot) + self.beam / 2
            out.append(_box("beam%d" % i, (x, 0, h / 2), (self.beam / 2, 0.4, h / 2), "0.7 0.55 0.35 1", self.ground))
            i += 1
        return out

TERRAINS = {
    "floor": lambda seed: [_plane()],
    "grass": lambda seed: [_plane(ground="grass")],
    "snow": lambda seed: [_plane(ground="snow")],
    "rocks": lambda seed: _stones(seed, 0.02, 160, "0.55 0.5 0.45 1"),
    "marble": lambda seed: _stones(seed, 0.035, 70, "0.92 0.92 0.9 1"),
    "step": lambda seed: Step(0.08, START_FRONT, 0.4).geoms(seed),
    "gap": lambda seed: Gap().geoms(seed),
    "frame": lambda seed: _frame(),
}


def terrain_xml(name, seed=0):
    """The worldbody geoms of terrain `name` (a known name, or a terrain object such as a Ledge);
    ValueError names the known terrains."""
    if not isinstance(name, str):
        return "\n    ".join(name.geoms(seed))
    if name not in TERRAINS:
        raise ValueError("unknown terrain %r; known: %s" % (name, ", ".join(sorted(TERRAINS))))
    return "\n    ".join(TERRAINS[name](seed))
