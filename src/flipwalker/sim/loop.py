"""GaitLoop: the one loop that runs controllers over a physics at the gait rate, for every user of the twin.

One tick: tick every controller (a Sequencer or a Controller: each reads its body's sensors and sets its
actuators), step the physics one gait period, then call the hooks with the controllers' outcomes (a
video's frame, a recorder's tick, a viewer). The experiments, the served twin and the Gymnasium env all
tick through it, so the twin you serve is the twin you measure: the same commands on the same seed give
the same trajectory, bit for bit. The period must be a whole number of physics steps: a loop that rounded
would run the gait at another rate than the robot's.
"""

from flipwalker.gait import GAIT_DT


def whole_steps(period: float, step: float):
    """How many `step`s make `period` (both s), or None where they make no whole number of at least one."""
    steps = period / step if step > 0 else 0.0
    return int(round(steps)) if round(steps) >= 1 and abs(steps - round(steps)) <= 1e-9 * steps else None


class GaitLoop:
    """`controllers` (anything with tick() -> outcome) over `physics` (a sim.physics.World or Twin), every
    `period` s of simulated time; `hooks`: callables hook(outcomes) after each step."""

    def __init__(self, physics, controllers=(), period=GAIT_DT, hooks=()):
        self.steps = whole_steps(period, physics.timestep)
        if self.steps is None:
            raise ValueError("a loop period of %g s is not a whole number of the physics' %g s steps"
                             % (period, physics.timestep))
        self.physics, self.controllers, self.hooks = physics, list(controllers), list(hooks)
        self.period = self.steps * physics.timestep

    def tick(self):
        """One gait period; returns each controller's outcome of this tick (None while it runs on)."""
        outcomes = [controller.tick() for controller in self.controllers]
        self.physics.step(self.steps)
        for hook in self.hooks:
            hook(outcomes)
        return outcomes
