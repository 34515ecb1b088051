"""The LiPo battery of N Crazyflies: pm.vbat sags with motor load and falls with charge used.

Terminal voltage = OCV(state of charge) - current * internal resistance. The current is the
electronics' draw plus the motors', which scales with total thrust to the power 1.5 (momentum
theory: induced power ~ T^1.5) from the hover current. Constants: firmware_params/crazyflie_2_1.yaml.
"""

from __future__ import annotations

import numpy as np

from firmware_params import CrazyflieConstants

PM_STATE_BATTERY = 0
PM_STATE_LOW_POWER = 3
PM_STATE_SHUTDOWN = 4


class Battery:
    """State of charge (N,) in 0..1 and the last terminal voltage (N,) V and current (N,) A."""

    def __init__(self, n: int, constants: CrazyflieConstants, start_v: float | None = None):
        self.c = constants
        start_soc = 1.0 if start_v is None else float(np.interp(start_v, constants.battery_ocv_v, constants.battery_ocv_soc))
        self.soc = np.full(n, start_soc)
        self.current = np.full(n, constants.battery_electronics_current_a)
        self.powered = np.ones(n, dtype=bool)
        self.vbat = self._terminal_voltage()

    def _terminal_voltage(self) -> np.ndarray:
        ocv = np.interp(self.soc, self.c.battery_ocv_soc, self.c.battery_ocv_v)
        return np.where(self.powered, ocv - self.current * self.c.battery_internal_resistance_ohm, 0.0)

    def update(self, dt: float, total_thrust_n: np.ndarray) -> np.ndarray:
        """Draw current for dt seconds at the given total motor thrust (N,) N; returns vbat (N,) V.

        A drone whose loaded voltage falls below the critical level shuts down (powered False).
        """
        c = self.c
        hover_thrust = c.mass_kg * c.gravity_mps2
        motor_current = (c.battery_hover_current_a - c.battery_electronics_current_a) * (np.maximum(total_thrust_n, 0.0) / hover_thrust) ** 1.5
        self.current = np.where(self.powered, c.battery_electronics_current_a + motor_current, 0.0)
        self.soc = np.maximum(self.soc - self.current * dt / (c.battery_capacity_ah * 3600.0), 0.0)
        self.vbat = self._terminal_voltage()
        self.powered &= self.vbat >= c.battery_critical_v
        self.vbat[~self.powered] = 0.0
        return self.vbat

    def cut(self, mask: np.ndarray) -> None:
        """Power lost (battery unplugged or dead) on the drones in mask."""
        self.powered &= ~mask
        self.vbat = np.where(self.powered, self.vbat, 0.0)

    def pm_state(self) -> np.ndarray:
        """(N,) pm.state: 0 on battery, 3 low power (below PM_BAT_LOW_VOLTAGE), 4 shut down."""
        return np.where(~self.powered, PM_STATE_SHUTDOWN, np.where(self.vbat < self.c.battery_low_v, PM_STATE_LOW_POWER, PM_STATE_BATTERY))
