"""The firmware's own drivers on a SITL board wired to the twin: what their pins and bus do to the physics."""

import importlib
import io
import math

import pytest

from flipwalker.design.params import MODEL_L
from flipwalker.sitl import bundle
from flipwalker.sitl.board import Board, Halt
from flipwalker.sitl.session import Session

SERVO_DEG = 0.05  # one duty_u16 step of a 50 Hz pulse is 0.3 us: 0.04 degrees of the DS3225's 270


@pytest.fixture(scope="module")
def session():
    with Session(MODEL_L, seed=0, spread=False) as made:
        yield made


def _drivers(session, board):
    """The bundle's modules imported on `board` as it boots: {name: module} of its drivers, and machine."""
    with bundle.installed(session.folder, board, io.StringIO()) as names:
        bundle.boot(board, names)
        return {name: importlib.import_module("drivers." + name) for name in ("servo", "motor", "mpu6050", "ina226")}


def _board(session, **wiring):
    """A fresh board on the session's twin, wired as the bundle's settings with `wiring` changes merged."""
    settings = {key: (dict(value) if isinstance(value, dict) else value) for key, value in session.settings.items()}
    for key, value in wiring.items():
        settings[key] = dict(settings[key], **value)
    return Board(session.twin, session.clock, settings)


def _target(twin, segment):
    return twin.data.ctrl[twin.model.actuator("servo_" + segment).id]


def test_a_servo_pulse_becomes_the_twins_leg_target_through_the_horn_and_its_mounting(session):
    board = _board(session, servos={"b": {"pin": 14, "trim_deg": 5.0, "invert": True}})
    drivers = _drivers(session, board)
    a = drivers["servo"].Servo(pin=13)
    a.set(math.radians(60.0))
    assert abs(board.pwms[13].high_us() - (1500 + 60 * 2000 / 270)) < 0.5  # 500-2500 us over 270 degrees
    assert abs(math.degrees(_target(session.twin, "a")) - 60.0) < SERVO_DEG
    b = drivers["servo"].Servo(pin=14, trim_deg=5.0, invert=True, limit_deg=130.0)
    b.set(math.radians(60.0))  # the trim and the mirror the config names are the board's own: 60 degrees
    assert abs(math.degrees(_target(session.twin, "b")) - 60.0) < SERVO_DEG
    board.servos[14][2] = 0.0  # a horn fitted without the offset the trim corrects
    b.set(math.radians(60.0))
    assert abs(math.degrees(_target(session.twin, "b")) - 55.0) < SERVO_DEG


def test_the_motor_drivers_pins_become_the_twins_wheel_duty(session):
    board = _board(session)
    motor = _drivers(session, board)["motor"].Motor(pwm=25, dir=26, dir2=32)
    wheel = session.twin.model.actuator("wheel_left").id
    motor.set(-0.4)
    assert abs(session.twin.data.ctrl[wheel] + 0.4) < 1 / 65535
    assert (board.levels[26], board.levels[32]) == (1, 0)
    motor.set(0.75)
    assert abs(session.twin.data.ctrl[wheel] - 0.75) < 1 / 65535
    motor.set(0.0)
    assert session.twin.data.ctrl[wheel] == 0.0


def test_the_imus_and_the_cell_reach_the_drivers_as_the_chips_encode_them(session):
    board = _board(session, imu={"b": {"address": 0x69, "axes": [1, -2, -3]}})
    drivers = _drivers(session, board)
    bus = board.machine.I2C(0, scl=board.machine.Pin(22), sda=board.machine.Pin(21), freq=400000)
    for segment, address in (("a", 0x68), ("b", 0x69)):
        axes = (1, -2, -3) if segment == "b" else (1, 2, 3)
        acc, gyro = drivers["mpu6050"].MPU6050(bus, address, axes).read()
        assert math.dist(acc, (0.0, 0.0, 9.80665)) < 0.4  # lying flat at rest: bias, noise, 1.2 mm/s^2 counts
        assert max(map(abs, gyro)) < 0.05
    raw_z = bus.readfrom_mem(0x69, 0x3F, 2)
    assert raw_z[0] & 0x80  # b's chip is mounted upside down: its own z reads -1 g
    ina = drivers["ina226"].INA226(bus, 0x40, 0.01, 6.0)  # the config's 10 mOhm shunt
    assert abs(ina.volts() - session.twin.power.volts) <= 1.25e-3
    assert abs(ina.amps() - session.twin.power.amps) <= 2 * ina.current_lsb
    wrong = board.machine.I2C(0, scl=board.machine.Pin(18), sda=board.machine.Pin(19))
    with pytest.raises(OSError):  # nothing on a bus the chips are not wired to: no ACK
        drivers["mpu6050"].MPU6050(wrong, 0x68)


def test_a_starved_watchdog_resets_the_board_and_stops_its_wheels(session):
    board = _board(session)
    motor = _drivers(session, board)["motor"].Motor(pwm=25, dir=26, dir2=32)
    motor.set(0.5)
    wdt = board.machine.WDT(timeout=100)
    session.clock.wait(0.08)
    wdt.feed()
    session.clock.wait(0.08)
    assert board.halts == []  # fed in time
    session.clock.wait(0.04)
    assert board.halts and board.halts[-1]["reboot"] and "watchdog" in board.halts[-1]["reason"]
    assert session.twin.data.ctrl[session.twin.model.actuator("wheel_left").id] == 0.0
    motor.set(0.5)  # the old firmware's objects drive nothing on a board that reset
    assert session.twin.data.ctrl[session.twin.model.actuator("wheel_left").id] == 0.0
    with pytest.raises(Halt):
        board.check()
    assert board.cause == board.machine.WDT_RESET
