"""The firmware supervisor (supervisor.c, supervisor_state_machine.c) for N drones, run at 25 Hz.

It arms (auto-arming, as in a default build), detects flight, watches the setpoint age (level
out after 500 ms, free fall then Locked after 2000 ms), latches emergency stops (supervisor
command, stabilizer.stop, an expired emergency-stop watchdog), detects tumbling (Crashed until
recovered) and publishes the supervisor.info bitfield (crazyflie-facts D.6).
"""

from __future__ import annotations

import numpy as np

from firmware_params import CrazyflieConstants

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


_IS_ARMED = _state_table(_ARMED_STATES)
_IS_MOTORS_ALLOWED = _state_table(_MOTORS_ALLOWED)
_IS_CAN_FLY = _state_table(_CAN_FLY)


class Supervisor:
    """Supervisor state (N,) and the timers behind it; all times are sim seconds.

    The simulation starts after boot: pre-flight checks passed and auto-armed (ReadyToFly).
    """

    def __init__(self, n: int, constants: CrazyflieConstants):
        self.c = constants
        self.state = np.full(n, READY_TO_FLY, dtype=np.int64)
        self.auto_arm = np.ones(n, dtype=bool)
        self.last_motor_on = np.full(n, -np.inf)  # (N,) when a motor last ran above idle (set by the 1 kHz loop)
        self.landed_since = np.zeros(n)
        self.tilt_since = np.full(n, np.inf)
        self.upside_down_since = np.full(n, np.inf)
        self.tumbled = np.zeros(n, dtype=bool)
        self.emergency = np.zeros(n, dtype=bool)
        self.keepalive_at = np.full(n, np.nan)

    def update(self, t: float, setpoint_age: np.ndarray, acc_z_g: np.ndarray, tumble_check: np.ndarray,
               landed_timeout_s: np.ndarray) -> None:
        """One 25 Hz supervisor step: tumble detection, watchdogs, emergency stops, state transitions."""
        c = self.c
        low = acc_z_g < c.tumble_low_g
        upside_down = acc_z_g < c.tumble_upside_down_g
        self.tilt_since = np.where(low, np.minimum(self.tilt_since, t), np.inf)
        self.upside_down_since = np.where(upside_down, np.minimum(self.upside_down_since, t), np.inf)
        self.tumbled = tumble_check & (
            (t - self.tilt_since > c.tumble_low_time_s) | (t - self.upside_down_since > c.tumble_upside_down_time_s)
        )
        watchdog_expired = np.isfinite(self.keepalive_at) & (t - self.keepalive_at > c.emergency_stop_watchdog_s)
        self.emergency |= watchdog_expired
        flying = t - self.last_motor_on < c.flying_detect_window_s
        s = self.state
        new = s.copy()
        in_flight = (s == FLYING) | (s == WARNING_LEVEL_OUT)
        new[(s == PRE_FLIGHT_CHECKS_NOT_PASSED) & ~self.tumbled] = PRE_FLIGHT_CHECKS_PASSED
        new[(s == PRE_FLIGHT_CHECKS_PASSED) & self.auto_arm & ~self.tumbled] = READY_TO_FLY
        new[(s == READY_TO_FLY) & ~self.auto_arm] = PRE_FLIGHT_CHECKS_PASSED
        new[(s == READY_TO_FLY) & self.auto_arm & flying] = FLYING
        new[(s == LANDED) & flying] = FLYING
        new[(s == LANDED) & ~flying & (t - self.landed_since > landed_timeout_s)] = RESET
        new[s == RESET] = PRE_FLIGHT_CHECKS_NOT_PASSED
        new[in_flight & (setpoint_age <= c.commander_wdt_level_out_s)] = FLYING
        new[in_flight & (setpoint_age > c.commander_wdt_level_out_s)] = WARNING_LEVEL_OUT
        new[in_flight & (setpoint_age > c.commander_wdt_shutdown_s)] = EXCEPT_FREE_FALL
        touched_down = in_flight & ~flying & (new != EXCEPT_FREE_FALL)
        new[touched_down] = LANDED
        self.landed_since[touched_down] = t
        new[in_flight & self.tumbled] = CRASHED
        new[s == EXCEPT_FREE_FALL] = LOCKED
        emergency = self.emergency & (s != LOCKED) & (s != EXCEPT_FREE_FALL)
        new[emergency] = EXCEPT_FREE_FALL
        new[s == LOCKED] = LOCKED
        self.state = new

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

    def motors_allowed(self) -> np.ndarray:
        """(N,) True in the states where the firmware lets the motors run."""
        return _IS_MOTORS_ALLOWED[self.state] & ~self.emergency

    def can_fly(self) -> np.ndarray:
        """(N,) True where the high-level commander may inject setpoints (and is not blocked)."""
        return _IS_CAN_FLY[self.state] & ~self.emergency

    def level_out(self) -> np.ndarray:
        """(N,) True while the supervisor overrides the setpoint to level the drone (Warning, level out)."""
        return self.state == WARNING_LEVEL_OUT

    def info(self, hl_active: np.ndarray, hl_finished: np.ndarray, hl_disabled: np.ndarray) -> np.ndarray:
        """(N,) uint16 supervisor.info bitfield (crazyflie-facts D.6)."""
        s = self.state
        bits = np.zeros(s.shape[0], dtype=np.uint16)
        bits |= np.where(s == PRE_FLIGHT_CHECKS_PASSED, BIT_CAN_BE_ARMED, 0).astype(np.uint16)
        bits |= np.where(_IS_ARMED[s], BIT_ARMED, 0).astype(np.uint16)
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
