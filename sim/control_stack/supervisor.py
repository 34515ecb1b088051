"""The firmware supervisor (supervisor.c, supervisor_state_machine.c) for N drones, run at 25 Hz.

It arms (auto-arming, as in a default build), detects flight, watches the setpoint age (level
out after 500 ms, free fall then Locked after 2000 ms), latches emergency stops (supervisor
command, stabilizer.stop, an expired emergency-stop watchdog), detects tumbling (Crashed until
recovered) and publishes the supervisor.info bitfield (crazyflie-facts D.6).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from firmware_params import CrazyflieConstants
from sim.jit import kernel
from sim.params import KernelParams

PRE_FLIGHT_CHECKS_NOT_PASSED = 0
PRE_FLIGHT_CHECKS_PASSED = 1
READY_TO_FLY = 2
FLYING = 3
LANDED = 4
RESET = 5
WARNING_LEVEL_OUT = 6
EXCEPT_FREE_FALL = 7
LOCKED = 8
CRASHED = 9

BIT_CAN_BE_ARMED = 1 << 0
BIT_ARMED = 1 << 1
BIT_AUTO_ARMED = 1 << 2
BIT_CAN_FLY = 1 << 3
BIT_FLYING = 1 << 4
BIT_TUMBLED = 1 << 5
BIT_LOCKED = 1 << 6
BIT_CRASHED = 1 << 7
BIT_HL_ACTIVE = 1 << 8
BIT_HL_FINISHED = 1 << 9
BIT_HL_DISABLED = 1 << 10

_ARMED_STATES = (READY_TO_FLY, FLYING, WARNING_LEVEL_OUT, LANDED)
_MOTORS_ALLOWED = (READY_TO_FLY, FLYING, WARNING_LEVEL_OUT, LANDED)
_CAN_FLY = (READY_TO_FLY, FLYING, WARNING_LEVEL_OUT, LANDED)


def _state_table(states: tuple[int, ...]) -> np.ndarray:
    """Lookup table over state numbers: True for the listed states."""
    table = np.zeros(CRASHED + 1, dtype=bool)
    table[list(states)] = True
    return table


IS_ARMED = _state_table(_ARMED_STATES)
IS_MOTORS_ALLOWED = _state_table(_MOTORS_ALLOWED)
IS_CAN_FLY = _state_table(_CAN_FLY)

MS_PER_S = 1000.0


class SupervisorConstants(NamedTuple):
    """The supervisor's thresholds (g, s) and gravity (m/s^2), from firmware_params."""

    tumble_low_g: float
    tumble_upside_down_g: float
    tumble_low_time: float
    tumble_upside_down_time: float
    emergency_watchdog: float
    flying_window: float
    wdt_level_out: float
    wdt_shutdown: float
    gravity: float


class SupervisorState(NamedTuple):
    """The supervisor's state (N,) int64, its flags (N,) bool and timers (N,) sim s, and its constants."""

    state: np.ndarray
    auto_arm: np.ndarray
    tumbled: np.ndarray
    emergency: np.ndarray
    last_motor_on: np.ndarray  # when a motor last ran above idle (set by the 1 kHz loop)
    landed_since: np.ndarray
    tilt_since: np.ndarray
    upside_down_since: np.ndarray
    keepalive_at: np.ndarray  # the last emergency-stop keep-alive, NaN before the first
    k: SupervisorConstants


@kernel
def supervisor_update(t, sup, setpoint_timestamp, acc, params, lo, hi):
    """One 25 Hz supervisor step of drones lo..hi-1 (Supervisor.update); acc (N, 3) is the last accelerometer reading, m/s^2."""
    k, values = sup.k, params.values
    for i in range(lo, hi):
        if values[i, params.stop] != 0.0:
            sup.emergency[i] = True
        acc_z_g = acc[i, 2] / k.gravity
        if acc_z_g < k.tumble_low_g:
            sup.tilt_since[i] = min(sup.tilt_since[i], t)
        else:
            sup.tilt_since[i] = np.inf
        if acc_z_g < k.tumble_upside_down_g:
            sup.upside_down_since[i] = min(sup.upside_down_since[i], t)
        else:
            sup.upside_down_since[i] = np.inf
        tumbled = values[i, params.tumble_check] != 0.0 and (
            t - sup.tilt_since[i] > k.tumble_low_time or t - sup.upside_down_since[i] > k.tumble_upside_down_time
        )
        sup.tumbled[i] = tumbled
        keepalive = sup.keepalive_at[i]
        if np.isfinite(keepalive) and t - keepalive > k.emergency_watchdog:
            sup.emergency[i] = True
        flying = t - sup.last_motor_on[i] < k.flying_window
        auto_arm = sup.auto_arm[i]
        age = t - setpoint_timestamp[i]
        landed_timeout = values[i, params.landed_timeout] / MS_PER_S
        s = sup.state[i]
        new = s
        in_flight = s == FLYING or s == WARNING_LEVEL_OUT
        if s == PRE_FLIGHT_CHECKS_NOT_PASSED and not tumbled:
            new = PRE_FLIGHT_CHECKS_PASSED
        if s == PRE_FLIGHT_CHECKS_PASSED and auto_arm and not tumbled:
            new = READY_TO_FLY
        if s == READY_TO_FLY and not auto_arm:
            new = PRE_FLIGHT_CHECKS_PASSED
        if s == READY_TO_FLY and auto_arm and flying:
            new = FLYING
        if s == LANDED and flying:
            new = FLYING
        if s == LANDED and not flying and t - sup.landed_since[i] > landed_timeout:
            new = RESET
        if s == RESET:
            new = PRE_FLIGHT_CHECKS_NOT_PASSED
        if in_flight:
            if age > k.wdt_shutdown:
                new = EXCEPT_FREE_FALL
            elif age > k.wdt_level_out:
                new = WARNING_LEVEL_OUT
            else:
                new = FLYING
            if not flying and new != EXCEPT_FREE_FALL:
                new = LANDED
                sup.landed_since[i] = t
            if tumbled:
                new = CRASHED
        if s == EXCEPT_FREE_FALL:
            new = LOCKED
        if sup.emergency[i] and s != LOCKED and s != EXCEPT_FREE_FALL:
            new = EXCEPT_FREE_FALL
        if s == LOCKED:
            new = LOCKED
        sup.state[i] = new


class Supervisor:
    """Supervisor state (N,) and the flags and timers behind it (the record the kernel takes); all times are sim seconds.

    The simulation starts after boot: pre-flight checks passed and auto-armed (ReadyToFly).
    """

    def __init__(self, n: int, constants: CrazyflieConstants):
        c = constants
        self.c = constants
        self.record = SupervisorState(
            state=np.full(n, READY_TO_FLY, dtype=np.int64),
            auto_arm=np.ones(n, dtype=bool),
            tumbled=np.zeros(n, dtype=bool),
            emergency=np.zeros(n, dtype=bool),
            last_motor_on=np.full(n, -np.inf),
            landed_since=np.zeros(n),
            tilt_since=np.full(n, np.inf),
            upside_down_since=np.full(n, np.inf),
            keepalive_at=np.full(n, np.nan),
            k=SupervisorConstants(
                float(c.tumble_low_g), float(c.tumble_upside_down_g), float(c.tumble_low_time_s),
                float(c.tumble_upside_down_time_s), float(c.emergency_stop_watchdog_s), float(c.flying_detect_window_s),
                float(c.commander_wdt_level_out_s), float(c.commander_wdt_shutdown_s), float(c.gravity_mps2),
            ),
        )
        self.state, self.auto_arm, self.tumbled, self.emergency = self.record[:4]
        self.keepalive_at = self.record.keepalive_at

    def update(self, t: float, setpoint_timestamp: np.ndarray, acc: np.ndarray, params: KernelParams) -> None:
        """One 25 Hz supervisor step: a nonzero stabilizer.stop latches an emergency stop, then tumble detection,
        watchdogs, emergency stops, state transitions (acc (N, 3) m/s^2)."""
        supervisor_update(t, self.record, setpoint_timestamp, acc, params, 0, self.state.shape[0])

    def emergency_stop(self, i: int) -> None:
        """Latch an emergency stop on drone i; applied at the next supervisor step (and motors stop then)."""
        self.emergency[i] = True

    def keepalive(self, i: int, t: float) -> None:
        """Emergency-stop watchdog keep-alive; the first one arms the 1000 ms watchdog."""
        self.keepalive_at[i] = t

    def arm(self, i: int, do_arm: bool) -> tuple[bool, bool]:
        """Arm or disarm request: (success, is_armed). Refused in flight, when locked or crashed."""
        if self.state[i] in (FLYING, WARNING_LEVEL_OUT, EXCEPT_FREE_FALL, LOCKED, CRASHED):
            return False, bool(self.state[i] in _ARMED_STATES)
        self.auto_arm[i] = bool(do_arm)
        if do_arm and self.state[i] == PRE_FLIGHT_CHECKS_PASSED:
            self.state[i] = READY_TO_FLY
        if not do_arm and self.state[i] in _ARMED_STATES:
            self.state[i] = PRE_FLIGHT_CHECKS_PASSED
        return True, bool(self.state[i] in _ARMED_STATES)

    def recover(self, i: int) -> tuple[bool, bool]:
        """Recover request after a crash: (success, recovered). Only Crashed and no longer tumbled can recover."""
        if self.state[i] != CRASHED or self.tumbled[i]:
            return False, False
        self.state[i] = RESET
        return True, True

    def can_fly(self) -> np.ndarray:
        """(N,) True where the high-level commander may inject setpoints (and is not blocked)."""
        return IS_CAN_FLY[self.state] & ~self.emergency

    def info(self, hl_active: np.ndarray, hl_finished: np.ndarray, hl_disabled: np.ndarray) -> np.ndarray:
        """(N,) uint16 supervisor.info bitfield (crazyflie-facts D.6)."""
        s = self.state
        bits = np.zeros(s.shape[0], dtype=np.uint16)
        bits |= np.where(s == PRE_FLIGHT_CHECKS_PASSED, BIT_CAN_BE_ARMED, 0).astype(np.uint16)
        bits |= np.where(IS_ARMED[s], BIT_ARMED, 0).astype(np.uint16)
        bits |= np.where(self.auto_arm, BIT_AUTO_ARMED, 0).astype(np.uint16)
        bits |= np.where(self.can_fly(), BIT_CAN_FLY, 0).astype(np.uint16)
        bits |= np.where((s == FLYING) | (s == WARNING_LEVEL_OUT), BIT_FLYING, 0).astype(np.uint16)
        bits |= np.where(self.tumbled, BIT_TUMBLED, 0).astype(np.uint16)
        bits |= np.where(s == LOCKED, BIT_LOCKED, 0).astype(np.uint16)
        bits |= np.where(s == CRASHED, BIT_CRASHED, 0).astype(np.uint16)
        bits |= np.where(hl_active, BIT_HL_ACTIVE, 0).astype(np.uint16)
        bits |= np.where(hl_finished, BIT_HL_FINISHED, 0).astype(np.uint16)
        bits |= np.where(hl_disabled, BIT_HL_DISABLED, 0).astype(np.uint16)
        return bits
