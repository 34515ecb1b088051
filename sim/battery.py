"""The LiPo battery of N Crazyflies: pm.vbat sags with motor load and falls with charge used.

Terminal voltage = OCV(state of charge) - current * internal resistance. The current is the
electronics' draw plus the motors', which scales with total thrust to the power 1.5 (momentum
theory: induced power ~ T^1.5) from the hover current. Constants: firmware_params/crazyflie_2_1.yaml.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from firmware_params import CrazyflieConstants
from sim.jit import borrowed, inlined_kernel, kernel

PM_STATE_BATTERY = 0
PM_STATE_LOW_POWER = 3
PM_STATE_SHUTDOWN = 4
SECONDS_PER_HOUR = 3600.0
THRUST_MARGIN = 1.01  # motor thrusts approach their maximum from below, within rounding
SOC_MARGIN = 1e-6  # beyond the rounding of the OCV table's inverse

class BatteryConstants(NamedTuple):
    """The cell model's constants (N, A, Ah, ohm, V) from firmware_params."""

    hover_thrust: float
    hover_current: float
    electronics_current: float
    capacity_ah: float
    internal_resistance: float
    critical_v: float


@inlined_kernel
def _interpolate(x, xp, fp):
    """np.interp for one x: piecewise linear through (xp, fp) (xp increasing), held at the ends."""
    if x <= xp[0]:
        return fp[0]
    last = xp.shape[0] - 1
    if x >= xp[last]:
        return fp[last]
    j = 0
    while xp[j + 1] <= x:
        j += 1
    return (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) * (x - xp[j]) + fp[j]


class BatteryState(NamedTuple):
    """N batteries: state of charge (N,) 0..1, current (N,) A, terminal voltage (N,) V, powered (N,) bool,
    the motor thrust (N,) N summed over the samples since the last update, the OCV table and the constants."""

    soc: np.ndarray
    current: np.ndarray
    vbat: np.ndarray
    powered: np.ndarray
    thrust_sum: np.ndarray
    ocv_soc: np.ndarray
    ocv_v: np.ndarray
    k: BatteryConstants


@inlined_kernel
def _terminal_voltages(battery, lo, hi):
    """vbat of drones lo..hi-1 := OCV(soc) - current * internal resistance where powered, else 0."""
    soc, current, vbat, powered = borrowed(battery.soc), borrowed(battery.current), borrowed(battery.vbat), borrowed(battery.powered)
    ocv_soc, ocv_v, k = borrowed(battery.ocv_soc), borrowed(battery.ocv_v), battery.k
    for i in range(lo, hi):
        ocv = _interpolate(soc[i], ocv_soc, ocv_v)
        vbat[i] = ocv - current[i] * k.internal_resistance if powered[i] else 0.0


@kernel
def terminal_voltages(battery):
    """Recompute every drone's vbat from its charge and current."""
    _terminal_voltages(battery, 0, battery.powered.shape[0])


@kernel
def battery_update(dt, thrust_sum, samples, battery, lo, hi):
    """Drones lo..hi-1 draw current for dt s at the mean total thrust thrust_sum / samples (N,) N; shut down below
    the critical voltage."""
    soc, current, vbat, powered = borrowed(battery.soc), borrowed(battery.current), borrowed(battery.vbat), borrowed(battery.powered)
    k = battery.k
    for i in range(lo, hi):
        load = max(thrust_sum[i] / samples, 0.0) / k.hover_thrust
        motor_current = (k.hover_current - k.electronics_current) * load**1.5
        current[i] = k.electronics_current + motor_current if powered[i] else 0.0
        soc[i] = max(soc[i] - current[i] * dt / (k.capacity_ah * SECONDS_PER_HOUR), 0.0)
    _terminal_voltages(battery, lo, hi)
    for i in range(lo, hi):
        if vbat[i] < k.critical_v:
            powered[i] = False
            vbat[i] = 0.0


class Battery:
    """State of charge (N,) in 0..1, the last terminal voltage (N,) V and current (N,) A, in the record the kernels take."""

    def __init__(self, n: int, constants: CrazyflieConstants, start_v: float | None = None):
        c = constants
        self.c = constants
        start_soc = 1.0 if start_v is None else float(np.interp(start_v, c.battery_ocv_v, c.battery_ocv_soc))
        self.record = BatteryState(
            soc=np.full(n, start_soc),
            current=np.full(n, float(c.battery_electronics_current_a)),
            vbat=np.zeros(n),
            powered=np.ones(n, dtype=bool),
            thrust_sum=np.zeros(n),
            ocv_soc=np.ascontiguousarray(c.battery_ocv_soc, dtype=float),
            ocv_v=np.ascontiguousarray(c.battery_ocv_v, dtype=float),
            k=BatteryConstants(
                float(c.mass_kg * c.gravity_mps2), float(c.battery_hover_current_a), float(c.battery_electronics_current_a),
                float(c.battery_capacity_ah), float(c.battery_internal_resistance_ohm), float(c.battery_critical_v),
            ),
        )
        self.soc, self.current, self.vbat, self.powered = self.record[:4]
        self.k, self.ocv_soc, self.ocv_v = self.record.k, self.record.ocv_soc, self.record.ocv_v
        terminal_voltages(self.record)

    def update(self, dt: float, total_thrust_n: np.ndarray) -> np.ndarray:
        """Draw current for dt seconds at the given total motor thrust (N,) N; returns vbat (N,) V.

        A drone whose loaded voltage falls below the critical level shuts down (powered False).
        """
        battery_update(float(dt), np.ascontiguousarray(total_thrust_n, dtype=float), 1.0, self.record, 0, self.powered.shape[0])
        return self.vbat

    def safe_soc(self, duration_s: float, thrust_max_n: float) -> float:
        """A state of charge above which a drone cannot shut down within duration_s s, whatever its four motors
        (at most thrust_max_n each) do: the loaded voltage of the most current it can draw stays above critical."""
        k = self.k
        load = 4.0 * thrust_max_n * THRUST_MARGIN / k.hover_thrust
        current = k.electronics_current + (k.hover_current - k.electronics_current) * load**1.5
        soc = float(np.interp(k.critical_v + current * k.internal_resistance, self.ocv_v, self.ocv_soc))
        return soc + current * duration_s / (k.capacity_ah * SECONDS_PER_HOUR) + SOC_MARGIN

    def lowest_powered_soc(self) -> float:
        """The least state of charge of the drones still powered (inf if none is)."""
        return float(np.min(self.soc, where=self.powered, initial=np.inf))

    def cut(self, mask: np.ndarray) -> None:
        """Power lost (battery unplugged or dead) on the drones in mask."""
        self.powered &= ~mask
        self.vbat[~self.powered] = 0.0

    def pm_state(self) -> np.ndarray:
        """(N,) pm.state: 0 on battery, 3 low power (below PM_BAT_LOW_VOLTAGE), 4 shut down."""
        return np.where(~self.powered, PM_STATE_SHUTDOWN, np.where(self.vbat < self.c.battery_low_v, PM_STATE_LOW_POWER, PM_STATE_BATTERY))
