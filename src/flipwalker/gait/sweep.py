"""The legs' sweep: where the `leg_rate` setting is set, each leg's command moves toward its goal at that
many rad/s, a step every gait tick, instead of jumping there for the servo to chase at its own speed.

Hobby-servo firmware often sweeps a servo so (a degree at a time); the paper's timelines read a flip of
about 1 s (Fig. 5, t = 4-5 s), where the DS3225 at its own speed lifts a segment in a third of that.
A sweep also halves the boost's peak: a servo chasing a far command draws its stall current.
None (the default): commands go straight to the body. MicroPython-safe: no imports.
"""


class Sweep:
    """Leg commands for `body`, swept at `rate` rad/s (None: straight through)."""

    def __init__(self, body, rate):
        self.body, self.rate = body, rate
        self.goal, self.command = {}, {}  # segment: rad, the goal, and the command the body has now
        self.last = None  # body time of the last step

    def set(self, segment, angle):
        """Sweep `segment`'s legs toward `angle` rad from where they were last commanded."""
        if self.rate is None:
            self.body.set_leg(segment, angle)
            return
        if segment not in self.command:
            self.command[segment] = self.body.leg_angle(segment)
        self.goal[segment] = angle

    def sweeping(self):
        """Whether a leg's command is still on its way to its goal."""
        return bool(self.goal)

    def hold(self, segment, angle):
        """Command `angle` now, unswept, and end any sweep of `segment` (a halt holds legs where they are)."""
        self.goal.pop(segment, None)
        self.command[segment] = angle
        self.body.set_leg(segment, angle)

    def step(self):
        """Move each swept command on by the rate times the time since the last step (a gait tick)."""
        if self.rate is None:
            return
        now = self.body.now()
        dt = 0.0 if self.last is None else now - self.last
        self.last = now
        reach = self.rate * dt
        for segment in list(self.goal):
            goal, at = self.goal[segment], self.command[segment]
            at = goal if abs(goal - at) <= reach else at + (reach if goal > at else -reach)
            self.command[segment] = at
            self.body.set_leg(segment, at)
            if at == goal:
                del self.goal[segment]
