"""sim.power: the rail supplies a PWM-driven motor its duty's share of the winding current, and nothing while it
brakes; the cell sags under the load."""

import pytest

from flipwalker.design.params import MODEL_L
from flipwalker.sim import Twin
from flipwalker.sim.power import RAIL_V, SERVO_STALL_A, PowerModel

IDLE = ((0.0, 0.0, 0.0),) * 4


def motors(servo=(0.0, 0.0, 0.0), wheel=(0.0, 0.0, 0.0)):
    return (servo, (0.0, 0.0, 0.0), wheel, (0.0, 0.0, 0.0))


def test_a_motor_the_driver_has_off_draws_nothing_however_it_spins():
    power = PowerModel(MODEL_L)
    assert power.rail_power(IDLE) == 0.0
    assert power.rail_power(motors(wheel=(0.0, -0.02, 10.0))) == 0.0  # spun by a flip, braking on its back-EMF
    assert power.rail_power(motors(wheel=(0.5, -0.02, 10.0))) == 0.0  # driven one way, torque the other: braking
    half, full = (power.rail_power(motors(wheel=(d, 0.02, 5.0))) for d in (0.5, 1.0))
    assert half == pytest.approx(0.5 * full) and full > 0  # the duty's share of the same winding current


def test_a_servo_at_stall_draws_its_stall_current_and_a_quarter_of_it_at_half_duty():
    power = PowerModel(MODEL_L)
    stall = MODEL_L.servo_stall_torque
    assert power.rail_power(motors(servo=(1.0, stall, 0.0))) == pytest.approx(RAIL_V * SERVO_STALL_A)
    assert power.rail_power(motors(servo=(0.5, 0.5 * stall, 0.0))) == pytest.approx(RAIL_V * SERVO_STALL_A / 4)


def test_the_wheels_a_flip_spins_cost_the_cell_nothing():
    twin = Twin(MODEL_L, seed=0)
    twin.advance(0.5)
    at_rest = twin.power.energy
    twin.data.qvel[twin.model.jnt_dofadr[twin.model.joint("wheel_left").id]] = 15.0  # spun, the driver off
    twin.advance(0.2)
    assert twin.power.energy - at_rest == pytest.approx(MODEL_L.idle_power * 0.2 / 1.0, rel=0.1)
