"""The operator of the paper's runs: FlipWalker was teleoperated, one button press per command (Section II-B),
so every timed figure the paper gives holds the operator's time between one command's end and the next.

The paper's Fig. 5 times the 180 mm gap crossing in whole seconds: the drive ends at t = 2 s and the flip
starts at 4 s; the repositioning ends at 15 s and the last flip starts at 17 s. Both waits read 2 s, and
at whole-second resolution each lies in 1.5-2.5 s. That is the operator here: PAUSE_S between commands,
or, where the robots are drawn (`run --spread`), a wait per command drawn uniform in PAUSE_S +- SPREAD_S
from a stream of the seed's own. The robot's own capability is the run without an operator (pause 0);
the CLI and the report print the two side by side, never one for the other.
"""

from __future__ import annotations

import numpy as np

PAUSE_S = 2.0  # Fig. 5: 2 s -> 4 s and 15 s -> 17 s between one command's end and the next
SPREAD_S = 0.5  # Fig. 5 gives whole seconds: each wait of 2 s lies within +- 0.5 s
STREAM = 20261224  # the spawn key of the operator's random stream (the robot's is sim.trials.STREAM)
MOST_S = 60.0  # a longer wait is no operator at a panel but a run left alone


def paper_pause(profile: dict | None) -> float:
    """The operator's wait in the paper's timed runs on the robot `profile` describes: its operator_pause_s
    where it names one (sim.profile.MECHANISMS; a reading of the paper fitted with the rest), else PAUSE_S."""
    from flipwalker.sim.profile import mechanism

    named = mechanism(profile, "operator_pause_s")
    return PAUSE_S if named is None else float(named)


class Operator:
    """The waits of one operator before each command after the first, s: `pause_s` each, or drawn per
    command uniform in pause_s +- SPREAD_S (never below 0) when `seed` is given; `waited` sums them."""

    def __init__(self, pause_s: float = PAUSE_S, seed: int | None = None):
        if not (isinstance(pause_s, (int, float)) and 0.0 <= pause_s <= MOST_S):
            raise ValueError(f"operator pause {pause_s!r} s: allowed 0 to {MOST_S:g} s")
        self.pause_s = float(pause_s)
        self._rng = None if seed is None else np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(STREAM,)))
        self.waited, self._commands = 0.0, 0

    def wait(self) -> float:
        """The time this operator takes before the next command, s."""
        if self._rng is None:
            return self.pause_s
        return max(0.0, self.pause_s + float(self._rng.uniform(-SPREAD_S, SPREAD_S)))

    def before_command(self, now, tick) -> None:
        """Wait before a command, unless it is the first: tick() (the robots at rest, their physics running)
        until now() has passed this operator's next wait, and count it in `waited`."""
        self._commands += 1
        if self._commands == 1:
            return
        wait = self.wait()
        end = now() + wait
        while now() < end - 1e-9:
            tick()
        self.waited += wait


def operated(phases: list, commands, pause_s: float = PAUSE_S) -> list:
    """A maneuver's phases [name, start s, end s, outcome] as the paper's operator would have timed them, one
    button a command with `pause_s` before each after the first: `commands(name)` is how many commands the
    phase takes (a flip each, a drive one). The twin's own times plus the waits before; the robot at rest
    through a wait, so the motions themselves are the twin's (a phase's inner waits all count by its end)."""
    out, waits = [], 0
    for name, start, end, outcome in phases:
        before = waits + (1 if out else 0)  # the wait before this phase's first command
        waits = before + commands(name) - 1
        out.append([name, round(start + pause_s * before, 2), round(end + pause_s * waits, 2), outcome])
    return out
