"""The ESP32 drivers and the robot Body against the fake board (runs on CPython and on MicroPython)."""

import errno
import json
import math

import config
import fake_machine
from drivers.ina226 import INA226
from drivers.motor import Motor
from drivers.mpu6050 import MPU6050
from drivers.servo import Servo
from fw_support import board, close, raises, robot, scratch, servo_pwm, settings


def test_servo_maps_270_degrees_linearly_onto_500_to_2500_us():
    board()
    servo = Servo(13)
    pwm = fake_machine.pwms[13]
    assert pwm.freq() == 50 and pwm.duty_u16() == 0  # limp until the first command
    for degrees, us in ((0, 1500), (135, 2500), (-135, 500), (90, 1500 + 2000 * 90 / 270)):
        servo.set(math.radians(degrees))
        assert close(pwm.high_us(), us, 0.4), (degrees, pwm.high_us())


def test_servo_refuses_targets_beyond_135_degrees_without_touching_the_pwm():
    board()
    servo = Servo(13)
    servo.set(math.radians(30))
    before = list(fake_machine.pwms[13].history)
    for bad in (math.radians(135.5), -math.radians(180), float("nan"), True, "10"):
        raises(ValueError, servo.set, bad)
    assert fake_machine.pwms[13].history == before


def test_servo_trim_and_inversion_stay_inside_the_span():
    board()
    raises(ValueError, Servo, 13, trim_deg=5)  # 135 + 5 would need more than half of 270
    servo = Servo(13, limit_deg=120, trim_deg=10, invert=True)
    servo.set(math.radians(120))
    assert close(fake_machine.pwms[13].high_us(), 1500 + 2000 * (-120 + 10) / 270, 0.4)
    raises(ValueError, servo.set, math.radians(121))


def test_servo_angle_estimate_slews_at_the_rated_speed():
    fake, _ = board()
    servo = Servo(13, speed_dps=400)
    servo.set(math.radians(90))
    fake.advance(0.1)
    assert close(math.degrees(servo.angle()), 40, 1e-6)
    servo.set(math.radians(-90))  # reverses from where it is, not from where it was going
    fake.advance(0.05)
    assert close(math.degrees(servo.angle()), 20, 1e-6)
    fake.advance(1.0)
    assert close(math.degrees(servo.angle()), -90, 1e-6)


def test_motor_sets_direction_pins_with_the_power_off_and_refuses_duty_beyond_one():
    board()
    motor = Motor(25, 26, 32)
    pwm, dir1, dir2 = fake_machine.pwms[25], motor.dir, motor.dir2
    motor.set(0.5)
    assert pwm.duty_u16() == 32768 and dir1.value() == 0 and dir2.value() == 1
    motor.set(-1)
    assert pwm.duty_u16() == 65535 and dir1.value() == 1 and dir2.value() == 0
    assert pwm.history[-2] == 0  # the duty dropped to zero before the direction changed
    for bad in (1.01, -2, float("nan"), None):
        raises((ValueError, TypeError), motor.set, bad)
    assert pwm.duty_u16() == 65535 and motor.duty == -1.0
    motor.set(0)
    assert pwm.duty_u16() == 0 and dir2.value() == 0


def test_fake_board_refuses_what_the_esp32_refuses():
    board()
    raises(ValueError, fake_machine.Pin, 24)  # no GPIO24 on the ESP32
    raises(ValueError, Motor, 34, 26)  # GPIO34..39 are input only
    pwm = fake_machine.PWM(fake_machine.Pin(18, fake_machine.Pin.OUT), freq=50)
    raises(ValueError, pwm.duty_u16, 65536)
    raises(ValueError, pwm.duty_u16, -1)
    raises(ValueError, fake_machine.Pin(19, fake_machine.Pin.IN).value, 1)
    error = raises(OSError, fake_machine.I2C(0).readfrom_mem, 0x41, 0, 2)
    assert error.args[0] == errno.ENODEV


def test_ina226_reads_the_cell_through_its_registers():
    _, chip = board(volts=3.30125, amps=0.35)
    ina = INA226(fake_machine.I2C(0), shunt_ohms=0.01, max_amps=6.0)  # the board's 10 mOhm shunt
    assert chip.regs[0x05] == 2796  # 0.00512 / (current LSB * R_shunt), datasheet eq. 1
    assert close(ina.volts(), 2641 * 1.25e-3, 1e-12)  # bus LSB 1.25 mV
    assert close(ina.amps(), 0.35, 2 * ina.current_lsb)
    assert close(ina.shunt_volts(), 0.0035, 2.5e-6)
    assert close(ina.watts(), 3.30125 * 0.35, 25 * ina.current_lsb)
    chip.measure(4.2, -0.5)  # charging: the current reverses sign
    assert close(ina.amps(), -0.5, 2 * ina.current_lsb)


def test_ina226_refuses_a_missing_or_foreign_chip():
    board(imus=())
    fake_machine.devices.pop(0x40)
    error = raises(OSError, INA226, fake_machine.I2C(0))
    assert error.args[0] == errno.ENODEV
    fake_machine.devices[0x40] = fake_machine.MPU6050Chip()
    raises(OSError, INA226, fake_machine.I2C(0))
    board()
    raises(ValueError, INA226, fake_machine.I2C(0), shunt_ohms=0.0001, max_amps=0.1)


def test_mpu6050_wakes_and_reads_si_units_in_the_segment_frame():
    board(imus=(0x68,))
    chip = fake_machine.devices[0x68]
    chip.move((0.5, -1.0, 25.0), (0.0, 6.0, -0.25))  # a landing and a flip: past the default 2 g, 250 deg/s
    acc, gyro = MPU6050(fake_machine.I2C(0)).read()
    for got, want in zip(acc + gyro, (0.5, -1.0, 25.0, 0.0, 6.0, -0.25)):
        assert close(got, want, 0.003), (got, want)
    flipped, _ = MPU6050(fake_machine.I2C(0), axes=(1, -2, -3)).read()
    assert close(flipped[1], 1.0, 0.003) and close(flipped[2], -25.0, 0.003)


def test_body_checks_before_any_actuator_moves():
    body, fake, _ = robot()
    cfg = settings()
    body.set_leg("a", math.radians(100))
    history = list(servo_pwm("a", cfg).history)
    raises(ValueError, body.set_leg, "a", math.radians(136))
    raises(ValueError, body.set_leg, "c", 0.1)
    assert servo_pwm("a", cfg).history == history
    left = fake_machine.pwms[cfg["motors"]["left"]["pwm"]]
    raises(ValueError, body.set_wheels, 0.5, 1.5)  # right is bad: left must not move either
    assert left.duty_u16() == 0
    body.set_wheels(0.5, -0.25)
    assert body.wheel_speeds() == (0.5 * cfg["wheel_rad_s"], -0.25 * cfg["wheel_rad_s"])
    fake.advance(1.0)
    assert close(body.leg_angle("a"), math.radians(100), 1e-9) and close(body.now(), 1.0, 1e-9)
    volts, amps = body.battery()
    assert close(volts, 3.9, 1.25e-3) and close(amps, 0.35, 1e-3)
    acc, _ = body.imu("b")
    assert close(acc[2], 9.81, 0.01)


def test_body_without_imus_says_so():
    body, _, _ = robot(imu={})
    raises(OSError, body.imu, "a")


def write_config(path, given):
    with open(path, "w") as f:
        f.write(given if isinstance(given, str) else json.dumps(given))


GOOD_WIFI = {"mode": "sta", "ssid": "lab", "password": "lab-password", "ap_password": "fallback-pass"}


def test_config_file_overrides_defaults_and_needs_a_token():
    path = scratch("flipwalker-config-test.json")
    write_config(path, {"token": "abcdefgh-123", "wifi": GOOD_WIFI})
    loaded = config.load(path)
    assert loaded["wifi"]["mode"] == "sta" and loaded["wifi"]["timeout_s"] == 15
    assert loaded["servos"] == config.DEFAULTS["servos"]
    for bad in ({"wifi": GOOD_WIFI}, {"token": "short", "wifi": GOOD_WIFI},
                {"token": "abcdefgh-123", "wifi": GOOD_WIFI, "pins": 3},
                {"token": "abcdefgh-123", "wifi": GOOD_WIFI, "imu": {"c": {"address": 104}}},
                {"token": "abcdefgh-123", "wifi": {"mode": "sta", "ssid": "lab"}}):
        write_config(path, bad)
        raises(ValueError, config.load, path)


def test_a_bad_config_on_the_board_is_refused_at_boot_with_one_line_naming_the_field():
    path = scratch("flipwalker-config-bad.json")
    base = {"token": "abcdefgh-123", "wifi": GOOD_WIFI}
    cases = (({"gait_hz": 0}, "'gait_hz' must be a whole number in 10..200, got 0"),
             ({"gait_hz": True}, "'gait_hz'"),
             ({"port": -1}, "'port'"),
             ({"servos": {"a": {"pin": 6}, "b": {"pin": 14}}}, "'servos.a.pin' must be an output GPIO"),
             ({"motors": "fast"}, "'motors' must be an object"),
             ({"wifi": {"mode": "ap", "ssid": "flipwalker", "password": "", "ap_password": "x" * 8}},
              "WPA2 only"),
             ({"wifi": {"mode": "sta", "ssid": "lab", "password": "secret", "ap_password": "x" * 8}},
              "'wifi.password' must be text of 8 to 63 characters"),
             ({"gait": {"retries": 1.5}}, "'gait.retries'"))
    for change, words in cases:
        given = dict(base)
        given.update(change)
        write_config(path, given)
        error = raises(ValueError, config.load, path)
        message = str(error)
        assert message.startswith(path + ": ") and words in message and "\n" not in message, (change, message)
        assert "secret" not in message  # a password is never echoed
    for text, words in (("{not json", "not JSON"), ("[1, 2]", "JSON object"), ("", "not JSON")):
        write_config(path, text)
        assert words in str(raises(ValueError, config.load, path)), text
    error = raises(ValueError, config.load, scratch("flipwalker-no-such-config.json"))
    assert "cannot be read" in str(error)
