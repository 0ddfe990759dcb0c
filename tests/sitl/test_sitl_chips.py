"""The chips as registers: what the MPU-6050 and INA226 put on the bus for what they measure."""

import math

from flipwalker.sitl.chips import INA226, MPU6050
from flipwalker.sitl.clock import TICKS_PERIOD, ticks_add, ticks_diff

G = 9.80665


class Clock:
    def __init__(self):
        self.t = 0.0

    def now(self):
        return self.t


def _words(raw):
    out = []
    for k in range(0, len(raw), 2):
        value = (raw[k] << 8) | raw[k + 1]
        out.append(value - 0x10000 if value & 0x8000 else value)
    return out


def test_mpu6050_encodes_at_its_full_scale_big_endian_and_saturates():
    clock = Clock()
    seen = {"acc": (-G, 0.5 * G, 5 * G), "gyro": (math.radians(100), -math.radians(2000), 0.0)}
    chip = MPU6050(lambda: (seen["acc"], seen["gyro"]), clock.now)
    assert chip.read(0x3B, 14) == bytes(14)  # asleep after power-up
    chip.write(0x6B, b"\x01")
    chip.write(0x1C, b"\x08")  # +-4 g: 8192 counts per g
    chip.write(0x1B, b"\x10")  # +-1000 deg/s: 32.8 counts per deg/s
    raw = chip.read(0x3B, 14)
    assert raw[:2] == b"\xe0\x00"  # -1 g = -8192, two's complement, high byte first
    ax, ay, az, _, gx, gy, gz = _words(raw)
    assert (ax, ay, az) == (-8192, 4096, 32767)  # 5 g saturates the +-4 g range
    assert (gx, gy, gz) == (3280, -32768, 0)
    chip.write(0x1C, b"\x18")  # +-16 g: the same 5 g now fits
    seen["acc"] = (0.0, 0.0, 5 * G)
    assert _words(chip.read(0x3B, 14))[2] == 32767  # the same conversion until the next sample
    clock.t += MPU6050.SAMPLE_S
    assert _words(chip.read(0x3B, 14))[2] == 5 * 2048
    assert chip.read(0x75, 1) == b"\x68"


def test_ina226_converts_once_per_averaged_conversion_and_derives_current_from_its_calibration():
    clock = Clock()
    cell = {"v": 3.7, "a": 0.5}
    chip = INA226(lambda: (cell["v"], cell["a"]), clock.now, shunt_ohms=0.1)
    chip.write(0x00, bytes((0x45, 0x27)))  # 16 averages of 1.1 ms bus + 1.1 ms shunt: 35.2 ms
    assert abs(chip.conversion_s() - 0.0352) < 1e-12
    chip.write(0x05, bytes((0x08, 0x00)))  # calibration 2048: current LSB = shunt LSB / R = 25 uA
    assert _words(chip.read(0x02, 2))[0] == round(3.7 / 1.25e-3)
    assert _words(chip.read(0x01, 2))[0] == 20000  # 50 mV over 2.5 uV
    assert _words(chip.read(0x04, 2))[0] == 20000  # eq. 3 with CAL 2048
    cell["a"] = -1.25  # 125 mV: past the shunt ADC's 81.92 mV
    clock.t += 0.035
    assert _words(chip.read(0x04, 2))[0] == 20000  # still the last conversion
    clock.t += 0.001
    assert _words(chip.read(0x01, 2))[0] == -32768
    assert chip.read(0xFE, 2) == b"\x54\x49"


def test_ticks_wrap_as_micropython_s_and_their_differences_do_not():
    near = TICKS_PERIOD - 5
    assert ticks_add(near, 10) == 5
    assert ticks_diff(ticks_add(near, 10), near) == 10
    assert ticks_diff(near, ticks_add(near, 10)) == -10
