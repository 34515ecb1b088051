"""The battery: pm.vbat sags under motor load and falls as charge is used, so low-battery logic can be tested."""

from __future__ import annotations

import numpy as np

from firmware_params import load_crazyflie_constants
from sim.battery import PM_STATE_LOW_POWER, PM_STATE_SHUTDOWN, Battery

CONSTANTS = load_crazyflie_constants()
HOVER = CONSTANTS.mass_kg * CONSTANTS.gravity_mps2


def test_voltage_sags_under_hover_load():
    battery = Battery(1, CONSTANTS)
    idle = battery.update(0.01, np.zeros(1))[0]
    loaded = battery.update(0.01, np.full(1, HOVER))[0]
    assert 0.2 < idle - loaded < 0.6


def test_voltage_falls_with_flight_time():
    battery = Battery(1, CONSTANTS)
    early = battery.update(1.0, np.full(1, HOVER))[0]
    for _ in range(120):
        battery.update(1.0, np.full(1, HOVER))
    assert battery.vbat[0] < early - 0.1


def test_low_battery_start_reports_low_power_in_flight():
    battery = Battery(1, CONSTANTS, start_v=3.45)
    battery.update(0.01, np.full(1, HOVER))
    assert battery.pm_state()[0] == PM_STATE_LOW_POWER


def test_empty_battery_shuts_the_drone_down():
    battery = Battery(1, CONSTANTS, start_v=3.1)
    for _ in range(100):
        battery.update(1.0, np.full(1, HOVER))
    assert not battery.powered[0] and battery.vbat[0] == 0.0 and battery.pm_state()[0] == PM_STATE_SHUTDOWN
