"""Floor 4: software in the loop. The firmware bundle `flipwalker firmware build` makes runs against the
MuJoCo twin, with the ESP32 faked at its pins and registers (machine, network, time) and backed by the
twin's physics; docs/sitl.md says what is faked at which level and what only a real board can show."""
