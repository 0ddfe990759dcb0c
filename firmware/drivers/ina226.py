"""TI INA226 power monitor over I2C: bus voltage, shunt current and power of the 18650 cell.

Registers (16 bit, big-endian): config 0x00, shunt 0x01 (2.5 uV/LSB), bus 0x02 (1.25 mV/LSB), power 0x03,
current 0x04, calibration 0x05; manufacturer id 0xFE = 0x5449 ("TI"), die id 0xFF = 0x2260.
"""

CONFIG, SHUNT, BUS, POWER, CURRENT, CALIBRATION, MANUFACTURER, DIE = 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0xFE, 0xFF
CONFIG_16_AVG_1MS = 0x4527  # 16 samples averaged, 1.1 ms conversions, shunt and bus continuous


class INA226:
    def __init__(self, i2c, address=0x40, shunt_ohms=0.01, max_amps=6.0):
        self.i2c, self.address = i2c, address
        if self._read(MANUFACTURER) != 0x5449 or self._read(DIE) >> 4 != 0x226:
            raise OSError("device at 0x%02x is not an INA226" % address)
        self.current_lsb = max_amps / 32768
        calibration = int(0.00512 / (self.current_lsb * shunt_ohms))
        if not 0 < calibration < 0x8000:
            raise ValueError("shunt %r ohm with %r A gives calibration %d, outside 1..32767"
                             % (shunt_ohms, max_amps, calibration))
        self.current_lsb = 0.00512 / (calibration * shunt_ohms)  # the LSB the integer calibration gives
        self._write(CONFIG, CONFIG_16_AVG_1MS)
        self._write(CALIBRATION, calibration)

    def _read(self, register):
        data = self.i2c.readfrom_mem(self.address, register, 2)
        return (data[0] << 8) | data[1]

    def _signed(self, register):
        value = self._read(register)
        return value - 0x10000 if value & 0x8000 else value

    def _write(self, register, value):
        self.i2c.writeto_mem(self.address, register, bytes(((value >> 8) & 0xFF, value & 0xFF)))

    def volts(self):
        return self._read(BUS) * 1.25e-3

    def amps(self):
        return self._signed(CURRENT) * self.current_lsb

    def watts(self):
        return self._read(POWER) * 25 * self.current_lsb

    def shunt_volts(self):
        return self._signed(SHUNT) * 2.5e-6
