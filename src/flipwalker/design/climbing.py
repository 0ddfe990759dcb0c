"""Climbing height, eq. (3) of the paper, its (d, L) surface (Fig. 3(b)) and the inverse question.

Geometry (Fig. 3(a)): B is segment B's interface centre at height h above the ground, A is segment A's,
|AB| = r + R, and C is A's servo axis at distance d from A along a line at angle 2 alpha - pi. The leg of
length L reaches from C to the ground at the leg-contact angle phi = pi + theta - 2 alpha, so
y_C = L sin(phi). With y_A = h - (r + R) cos(alpha) and y_C = y_A - d sin(2 alpha) this gives

    h = L sin(2 alpha - theta) + (r + R) cos(alpha) + d sin(2 alpha)            (eq. 3)

(see docs/paper-errata.md for why this, and not eq. (2) as printed, is the self-consistent form).
The cable constraint gamma = 2 alpha - pi >= pi/2 bounds alpha to [3 pi/4, pi]; the paper evaluates the
surface at the critical gamma_c = pi/2 (alpha = 3 pi/4) and theta = theta_max, which is also where h is
largest over the allowed alpha for every leg that matters (tests check this).

All functions take SI units and broadcast over numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flipwalker import paper
from flipwalker.design.params import Design, DesignError

ALPHA_CRITICAL = 3.0 * math.pi / 4.0
"""alpha at the critical gamma_c = 2 alpha - pi = pi/2, where the paper evaluates Fig. 3(b)."""

THETA_PAPER = paper.SERVO_ROM.si / 2.0
"""theta_max of the paper's servo (RoM 270 deg / 2), the default leg angle of the surface, rad."""

INTERFACE_PAPER = 0.032
"""|AB| = r + R of the paper's prototypes (12 + 20 mm), the default interface distance of the surface, m."""

D_RANGE = (0.005, 0.060)
"""Servo offsets d the surface and the inverse search span by default, m (the paper's d inside)."""

L_RANGE = (0.050, 0.300)
"""Leg lengths L the surface and the inverse search span by default, m (both models' L inside)."""


def gamma_of_alpha(alpha):
    """gamma = 2 alpha - pi, the angle between AC and the y axis (Section III-A)."""
    return 2.0 * np.asarray(alpha, dtype=float) - math.pi


def check_alpha(alpha) -> None:
    """Raise DesignError unless pi/2 <= gamma <= pi: the paper's constraint, and gamma is an arccos."""
    a = np.asarray(alpha, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < ALPHA_CRITICAL - 1e-12) or np.any(a > math.pi + 1e-12):
        raise DesignError("alpha", alpha, "3 pi/4 <= alpha <= pi rad (gamma = 2 alpha - pi >= pi/2)")


def height(d, leg, alpha=ALPHA_CRITICAL, theta=THETA_PAPER, interface=INTERFACE_PAPER):
    """Eq. (3): climbing height h for offset d, leg length L, joint angle alpha and leg angle theta, m.

    `interface` is |AB| = r + R (32 mm in the paper). Broadcasts over arrays; does not check ranges, so the
    surface stays a pure vectorised expression (callers validate through Design or check_alpha).
    """
    alpha = np.asarray(alpha, dtype=float)
    return (np.asarray(leg, dtype=float) * np.sin(2.0 * alpha - theta)
            + interface * np.cos(alpha) + np.asarray(d, dtype=float) * np.sin(2.0 * alpha))


def joint_points(d, leg, alpha, h, interface=INTERFACE_PAPER):
    """Points B, A, C of Fig. 3(a) from the coordinates the paper lists (self-consistent |AB| = r + R).

    Returns three (x, y) pairs. Used to check eq. (3) against the geometry it comes from.
    """
    b = (0.0, h)
    a = (interface * math.cos(alpha - math.pi / 2), interface * math.sin(alpha - math.pi / 2) + h)
    c = (a[0] + d * math.cos(2 * alpha - math.pi), a[1] + d * math.sin(2 * alpha - math.pi))
    return b, a, c


def leg_contact_angle(alpha, theta):
    """phi = pi + theta - 2 alpha, the angle between the leg and the ground, rad."""
    return math.pi + theta - 2.0 * alpha


def climbing_height(design: Design, alpha: float = ALPHA_CRITICAL, theta: float | None = None) -> float:
    """A design's predicted climbing height, m: eq. (3) at theta = theta_max and gamma_c = pi/2 by default."""
    check_alpha(alpha)
    theta = design.theta_max if theta is None else theta
    return float(height(design.servo_offset, design.leg_length, alpha, theta, design.interface_distance))


def implied_contact_angle(design: Design, h: float, alpha: float = ALPHA_CRITICAL) -> float:
    """The leg-contact angle phi that eq. (3) needs to reach height h with this design's d and L, rad.

    This puts a number on the paper's explanation of the trials: a measured height below the prediction
    means the real leg met the ground at a smaller phi than pi + theta_max - 2 alpha (Model S's thin tip).
    """
    y_c = h - design.interface_distance * math.cos(alpha) - design.servo_offset * math.sin(2 * alpha)
    ratio = y_c / design.leg_length
    if not -1.0 <= ratio <= 1.0:
        raise DesignError("h", h, f"a height the leg can reach (|y_C| <= L = {design.leg_length!r} m)")
    return math.asin(ratio)


def surface(d_range=D_RANGE, leg_range=L_RANGE, n: int = 61, theta: float = THETA_PAPER,
            alpha: float = ALPHA_CRITICAL, interface: float = INTERFACE_PAPER):
    """The (d, L) surface of Fig. 3(b): grids D, L (n x n, meshgrid 'xy' order) and H = h(D, L), all m."""
    d = np.linspace(*d_range, n)
    leg = np.linspace(*leg_range, n)
    dd, ll = np.meshgrid(d, leg)
    return dd, ll, height(dd, ll, alpha, theta, interface)


@dataclass(frozen=True)
class Solution:
    """The inverse of eq. (3) for one target height (all SI).

    leg_for_design: shortest leg that reaches the target with the design's own offset d.
    best_offset, best_leg: the shortest (so lightest) leg over the whole (d, L) grid, and its d.
    d, leg, feasible: the grid and its boolean mask h(d, L) >= target (leg longer than its mount).
    """

    target: float
    offset: float
    leg_for_design: float
    best_offset: float
    best_leg: float
    d: np.ndarray
    leg: np.ndarray
    feasible: np.ndarray

    @property
    def feasible_fraction(self) -> float:
        """Share of the grid that reaches the target."""
        return float(self.feasible.mean())


def shortest_leg(target: float, d, theta: float, alpha: float = ALPHA_CRITICAL,
                 interface: float = INTERFACE_PAPER):
    """Eq. (3) solved for L: the shortest leg that gives height `target` with offset d, m (broadcasts)."""
    s = math.sin(2 * alpha - theta)
    if s <= 0:
        raise DesignError("theta", theta, "a leg angle with sin(2 alpha - theta) > 0 (leg reaches down)")
    return (target - interface * math.cos(alpha) - np.asarray(d, dtype=float) * math.sin(2 * alpha)) / s


def solve(design: Design, target: float, d_range=D_RANGE, leg_range=L_RANGE, n: int = 121) -> Solution:
    """Which (d, L) reach climbing height `target` (m) with this design's theta_max and joint?

    Raises DesignError naming `height` when the target is not a positive finite number, or when no leg
    within leg_range reaches it for any d in d_range (so the answer would be outside sane bounds).
    """
    if not isinstance(target, (int, float)) or not math.isfinite(target) or target <= 0:
        raise DesignError("height", target, "a finite climbing height > 0 m")
    theta, rr = design.theta_max, design.interface_distance
    dd, ll, hh = surface(d_range, leg_range, n, theta, ALPHA_CRITICAL, rr)
    feasible = (hh >= target) & (ll > dd)
    if not feasible.any():
        need = float(np.max(shortest_leg(target, d_range[0], theta, ALPHA_CRITICAL, rr)))
        raise DesignError("height", target,
                          f"a height some leg of {leg_range[0] * 1e3:g}-{leg_range[1] * 1e3:g} mm reaches "
                          f"with d = {d_range[0] * 1e3:g}-{d_range[1] * 1e3:g} mm at theta_max = "
                          f"{math.degrees(theta):g} deg (it needs L = {need * 1e3:.1f} mm)")
    exact = shortest_leg(target, dd, theta, ALPHA_CRITICAL, rr)
    exact = np.where(feasible, np.clip(exact, np.maximum(dd, leg_range[0]), None), np.inf)
    i = np.unravel_index(np.argmin(exact), exact.shape)
    own = shortest_leg(target, design.servo_offset, theta, ALPHA_CRITICAL, rr)
    own = float(max(own, design.servo_offset))
    return Solution(target=target, offset=design.servo_offset, leg_for_design=own,
                    best_offset=float(dd[i]), best_leg=float(exact[i]), d=dd, leg=ll, feasible=feasible)
