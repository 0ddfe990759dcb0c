"""Section III-B: coupling, work condition, torques, and the flip ODE against energy conservation."""

import math

import numpy as np
import pytest

from flipwalker.design import MODEL_L, MODEL_S, DesignError
from flipwalker.design import flipping

G = 9.81


def test_com_and_inertia_by_hand():
    # Model L: segment 250 mm, R = 20 mm, so r = 125 - 20 = 105 mm; box 250 x 32 mm of 388.89 g.
    assert flipping.com_distance(MODEL_L) == pytest.approx(0.105)
    m = 0.77778 / 2
    assert flipping.inertia(MODEL_L) == pytest.approx(m * (0.25**2 + 0.032**2) / 12 + m * 0.105**2)


def test_cutoff_angle_solves_the_coupling_on_the_physical_branch():
    for design in (MODEL_S, MODEL_L, MODEL_L.with_(servo_rom=math.radians(150)),
                   MODEL_L.with_(leg_length=0.05, servo_offset=0.04)):
        g, th = flipping.cutoff_angle(design), design.theta_max
        d, leg = design.servo_offset, design.leg_length
        assert d * math.sin(g) == pytest.approx(leg * math.sin(th - g), abs=1e-12)
        assert 0 < g < math.pi  # the servo axis is above the ground
        # gamma + pi solves the same equation but puts the servo axis below the ground.
        assert d * math.sin(g + math.pi) == pytest.approx(leg * math.sin(th - g - math.pi), abs=1e-12)
        assert float(flipping.leg_angle(design, g)) == pytest.approx(th)


def test_cutoff_angle_special_case_by_hand():
    # theta_max = 90 deg: d sin g = L cos g, so tan g = L / d.
    design = MODEL_L.with_(servo_rom=math.pi)
    assert flipping.cutoff_angle(design) == pytest.approx(math.atan(0.1735 / 0.0268))


def test_leg_ratio_is_the_derivative_of_leg_angle():
    g = np.linspace(0.0, math.pi, 50)
    h = 1e-6
    numeric = (flipping.leg_angle(MODEL_L, g + h) - flipping.leg_angle(MODEL_L, g - h)) / (2 * h)
    assert np.allclose(flipping.leg_ratio(MODEL_L, g), numeric, atol=1e-6)
    assert float(flipping.leg_ratio(MODEL_L, 0.0)) == pytest.approx(1 + 26.8 / 173.5)


def test_min_torque_and_margin_by_hand():
    m, r = 0.77778 / 2, 0.105
    g = math.atan2(0.1735 * math.sin(3 * math.pi / 4), 0.0268 + 0.1735 * math.cos(3 * math.pi / 4))
    tau = m * G * r * (1 - math.sin(g)) / (3 * math.pi / 4)
    assert math.degrees(g) == pytest.approx(128.01, abs=0.01)
    assert flipping.min_flip_torque(MODEL_L) == pytest.approx(tau)
    assert flipping.torque_margin(MODEL_L) == pytest.approx(2.06 / tau)
    assert flipping.lift_off_torque(MODEL_L) == pytest.approx(m * G * r * 173.5 / (173.5 + 26.8))


def test_lossless_threshold_is_the_lift_off_torque():
    tau = flipping.lift_off_torque(MODEL_S)
    assert flipping.simulate_flip(MODEL_S, torque=1.02 * tau).made_it
    below = flipping.simulate_flip(MODEL_S, torque=0.98 * tau)
    assert not below.made_it and "lift" in below.reason
    # The paper's own minimum is far below what a segment starting at rest needs.
    assert not flipping.simulate_flip(MODEL_S, torque=1.5 * flipping.min_flip_torque(MODEL_S)).made_it


def _energy_at_vertical(design, tau):
    """1/2 I w^2 at gamma = pi/2 from the work-energy balance, worked out without the code's ODE."""
    m, r, d, leg = design.segment_mass, flipping.com_distance(design), design.servo_offset, design.leg_length
    theta_at_vertical = math.pi / 2 + math.asin(d / leg)  # d sin(pi/2) = L sin(theta - pi/2)
    work = tau * min(theta_at_vertical, design.theta_max)
    return work - m * G * r


@pytest.mark.parametrize("design", [MODEL_L, MODEL_L.with_(servo_rom=math.radians(150))])
def test_lossless_ode_conserves_energy(design):
    tau = 0.5
    f = flipping.simulate_flip(design, torque=tau)
    assert f.made_it and f.reason is None
    inertia = flipping.inertia(design)
    assert 0.5 * inertia * f.omega_vertical**2 == pytest.approx(_energy_at_vertical(design, tau), rel=1e-6)
    # Along the whole trajectory: kinetic + potential - servo work stays constant (zero).
    m, r = design.segment_mass, flipping.com_distance(design)
    work = tau * np.minimum(flipping.leg_angle(design, f.gamma), design.theta_max)
    total = 0.5 * inertia * f.omega**2 + m * G * r * np.sin(f.gamma) - work
    assert np.max(np.abs(total)) < 1e-6
    assert f.t_cutoff < f.flip_time and f.t_vertical < f.flip_time
    assert f.gamma[-1] == pytest.approx(math.pi)


def test_cutoff_before_vertical_uses_the_full_stroke():
    design = MODEL_L.with_(servo_rom=math.radians(150))  # theta_max 75 deg: cut-off below the vertical
    assert flipping.cutoff_angle(design) < math.pi / 2
    f = flipping.simulate_flip(design, torque=0.5)
    assert f.t_cutoff < f.t_vertical


def test_losses_slow_the_flip_and_bounces_settle():
    base = flipping.simulate_flip(MODEL_L, speed_limited=True)
    damped = flipping.simulate_flip(MODEL_L, speed_limited=True, damping=0.01)
    bouncy = flipping.simulate_flip(MODEL_L, speed_limited=True, restitution=0.5)
    assert damped.omega_vertical < base.omega_vertical and damped.flip_time > base.flip_time
    assert bouncy.made_it and bouncy.bounces > 0 and bouncy.settle_time > bouncy.flip_time
    assert base.bounces == 0 and base.settle_time == base.flip_time


def test_a_stiff_loss_stalls_the_flip_instead_of_hanging_or_overflowing():
    # c / I ~ 7e6 /s: an explicit solver needs ~1e8 steps for these 5 s; 1e300 overflowed it (math domain error).
    for damping in (1e4, flipping.MAX_DAMPING):
        f = flipping.simulate_flip(MODEL_L, damping=damping, speed_limited=True)
        assert not f.made_it and f.reason == "stalled before the vertical", (damping, f.reason)


def test_servo_speed_limit_caps_the_leg_speed():
    f = flipping.simulate_flip(MODEL_L, speed_limited=True)
    ideal = flipping.simulate_flip(MODEL_L)
    assert f.made_it and f.flip_time > 3 * ideal.flip_time
    # While gravity resists (below the vertical) the segment cannot outrun the servo's no-load speed;
    # past it gravity may, and then the leg tip simply leaves the ground (no torque, a leg cannot pull).
    rising = f.gamma < math.pi / 2
    leg_speed = f.omega[rising] * flipping.leg_ratio(MODEL_L, f.gamma[rising])
    assert np.max(leg_speed) <= MODEL_L.servo_no_load_speed * (1 + 1e-6)
    assert np.max(leg_speed) > 0.9 * MODEL_L.servo_no_load_speed


def test_a_very_elastic_landing_undoes_the_flip():
    # Landing at ~67 rad/s with e = 0.9 gives far more than the m g r needed to climb back over the vertical.
    f = flipping.simulate_flip(MODEL_L, restitution=0.9)
    assert not f.made_it and f.reason == "bounced back over the vertical" and f.flip_time is None


def test_threshold_rises_with_losses():
    lossless = flipping.flip_threshold(MODEL_S, rel_tol=1e-3)
    assert lossless == pytest.approx(flipping.lift_off_torque(MODEL_S), rel=2e-3)
    assert flipping.flip_threshold(MODEL_S, damping=0.02, rel_tol=1e-3) > lossless


@pytest.mark.parametrize("kwargs, name", [
    ({"torque": -1.0}, "torque"), ({"torque": float("nan")}, "torque"), ({"damping": -0.1}, "damping"),
    ({"restitution": 1.0}, "restitution"), ({"restitution": -0.1}, "restitution"),
    ({"t_max": 0.0}, "t_max"), ({"damping": float("inf")}, "damping"), ({"damping": 1e300}, "damping"),
])
def test_simulate_flip_rejects_bad_input(kwargs, name):
    with pytest.raises(DesignError) as e:
        flipping.simulate_flip(MODEL_L, **kwargs)
    assert e.value.field == name
