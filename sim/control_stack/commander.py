"""The firmware commander (commander.c, crtp_commander_generic.c) for N drones: stored setpoints and priorities.

Each generic setpoint type decodes to a setpoint_t exactly as the firmware does (every unspecified
mode disabled, every unspecified value 0). A setpoint is accepted only at a priority >= the
current one (DISABLE 0 < HIGHLEVEL 1 < CRTP 2 < EXTRX 3); at boot the null setpoint is held at
DISABLE. The age of the accepted setpoint drives the supervisor's watchdog.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim.control_stack import setpoint as sp
from sim.jit import inlined_kernel, kernel

PRIORITY_DISABLE = 0
PRIORITY_HIGHLEVEL = 1
PRIORITY_LOWEST = 1
PRIORITY_CRTP = 2
PRIORITY_EXTRX = 3

LEGACY_THRUST_MIN = 1000.0
LEGACY_THRUST_MAX = 60000.0
MANUAL_THRUST_BASE = 10001.0
MANUAL_THRUST_RANGE = 60000.0 - 10001.0


class Commanded(NamedTuple):
    """The setpoints the commander holds (modes (N,7), values (N,21)), their priorities (N,) and when each was
    accepted (N,) s."""

    modes: np.ndarray
    values: np.ndarray
    priority: np.ndarray
    timestamp: np.ndarray


class Commander:
    """Stored setpoints (modes (N,7), values (N,21)), their priorities (N,) and timestamps (N,) in sim seconds."""

    def __init__(self, n: int):
        self.modes, self.values = sp.null_setpoints(n)
        self.priority = np.full(n, PRIORITY_DISABLE, dtype=np.int64)
        self.timestamp = np.zeros(n)
        self.record = Commanded(self.modes, self.values, self.priority, self.timestamp)

    def set(self, mask: np.ndarray, modes: np.ndarray, values: np.ndarray, priority: int, t: float) -> np.ndarray:
        """Offer setpoints (rows of modes (N,7), values (N,21)) to the drones in mask (N,); returns the accepted mask."""
        return _offer(np.ascontiguousarray(mask, dtype=bool), modes, values, int(priority), float(t), self.record)

    def relax_priority(self, i: int) -> None:
        """notify-setpoint-stop: drop drone i's priority to LOWEST so the high-level commander can take over."""
        self.priority[i] = PRIORITY_LOWEST


@inlined_kernel
def accept(i, priority, t, commanded):
    """Whether drone i's commander takes a setpoint of this priority (>= the stored one); if so it stores priority and time."""
    if priority < commanded.priority[i]:
        return False
    commanded.priority[i] = priority
    commanded.timestamp[i] = t
    return True


@kernel
def _offer(mask, modes, values, priority, t, commanded):
    """Store the offered rows where mask and priority >= the stored priority; returns that accepted mask (N,)."""
    stored_modes, stored_values = commanded.modes, commanded.values
    accepted = np.zeros(mask.shape[0], dtype=np.bool_)
    for i in range(mask.shape[0]):
        if mask[i] and accept(i, priority, t, commanded):
            accepted[i] = True
            for m in range(modes.shape[1]):
                stored_modes[i, m] = modes[i, m]
            for v in range(values.shape[1]):
                stored_values[i, v] = values[i, v]
    return accepted


def _row() -> tuple[np.ndarray, np.ndarray]:
    modes, values = sp.null_setpoints(1)
    return modes[0], values[0]


def stop_setpoint() -> tuple[np.ndarray, np.ndarray]:
    """Generic type 0: all zeros; motors off, control loops reset."""
    return _row()


def velocity_world_setpoint(vx: float, vy: float, vz: float, yawrate_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Generic type 8: x, y, z velocity (world frame, m/s), yaw rate (deg/s, positive CCW)."""
    modes, values = _row()
    modes[[sp.MODE_X, sp.MODE_Y, sp.MODE_Z, sp.MODE_YAW]] = sp.VELOCITY
    values[sp.VEL] = (vx, vy, vz)
    values[sp.RATE_YAW] = yawrate_deg
    return modes, values


def hover_setpoint(vx_body: float, vy_body: float, yawrate_deg: float, z: float) -> tuple[np.ndarray, np.ndarray]:
    """Generic type 10: body-frame x/y velocity, yaw rate, absolute height."""
    modes, values = _row()
    modes[[sp.MODE_X, sp.MODE_Y]] = sp.VELOCITY
    modes[sp.MODE_Z] = sp.ABS
    modes[sp.MODE_YAW] = sp.VELOCITY
    values[sp.VEL_X], values[sp.VEL_Y] = vx_body, vy_body
    values[sp.POS_Z] = z
    values[sp.RATE_YAW] = yawrate_deg
    values[sp.VELOCITY_BODY] = 1.0
    return modes, values


def position_setpoint(x: float, y: float, z: float, yaw_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Generic type 7: absolute x, y, z (m) and yaw (deg)."""
    modes, values = _row()
    modes[[sp.MODE_X, sp.MODE_Y, sp.MODE_Z, sp.MODE_YAW]] = sp.ABS
    values[sp.POS] = (x, y, z)
    values[sp.ATT_YAW] = yaw_deg
    return modes, values


def full_state_setpoint(pos, vel, acc, quat_xyzw, rates_rad) -> tuple[np.ndarray, np.ndarray]:
    """Generic type 6: position, velocity, acceleration absolute, attitude quaternion, body rates (rad/s -> deg/s)."""
    modes, values = _row()
    modes[[sp.MODE_X, sp.MODE_Y, sp.MODE_Z]] = sp.ABS
    modes[sp.MODE_QUAT] = sp.ABS
    values[sp.POS], values[sp.VEL], values[sp.ACC] = pos, vel, acc
    values[sp.QUAT] = quat_xyzw
    values[sp.ATT_RATE] = np.degrees(np.asarray(rates_rad, dtype=float))
    return modes, values


def zdistance_setpoint(roll_deg: float, pitch_deg: float, yawrate_deg: float, z: float) -> tuple[np.ndarray, np.ndarray]:
    """Generic type 9: absolute roll/pitch (deg), yaw rate (deg/s), absolute height (m)."""
    modes, values = _row()
    modes[sp.MODE_Z] = sp.ABS
    modes[[sp.MODE_ROLL, sp.MODE_PITCH]] = sp.ABS
    modes[sp.MODE_YAW] = sp.VELOCITY
    values[sp.POS_Z] = z
    values[sp.ATT_ROLL], values[sp.ATT_PITCH] = roll_deg, pitch_deg
    values[sp.RATE_YAW] = yawrate_deg
    return modes, values


def manual_setpoint(roll_deg: float, pitch_deg: float, yawrate_deg: float, thrust_percent: float, rate: bool) -> tuple[np.ndarray, np.ndarray]:
    """Generic type 11: roll/pitch angles (or rates when rate), yaw rate, thrust in percent mapped to 10001..60000."""
    modes, values = _row()
    attitude_mode = sp.VELOCITY if rate else sp.ABS
    modes[[sp.MODE_ROLL, sp.MODE_PITCH]] = attitude_mode
    modes[sp.MODE_YAW] = sp.VELOCITY
    if rate:
        values[sp.RATE_ROLL], values[sp.RATE_PITCH] = roll_deg, pitch_deg
    else:
        values[sp.ATT_ROLL], values[sp.ATT_PITCH] = roll_deg, pitch_deg
    values[sp.RATE_YAW] = yawrate_deg
    values[sp.THRUST] = MANUAL_THRUST_BASE + float(np.clip(thrust_percent, 0.0, 100.0)) * 0.01 * MANUAL_THRUST_RANGE
    return modes, values


def legacy_rpyt_setpoint(roll_deg: float, pitch_deg: float, yawrate_deg: float, thrust: float) -> tuple[np.ndarray, np.ndarray]:
    """Legacy port 3 RPYT: roll/pitch angles, yaw rate negated (legacy), thrust below 1000 is 0, capped at 60000."""
    modes, values = _row()
    modes[[sp.MODE_ROLL, sp.MODE_PITCH]] = sp.ABS
    modes[sp.MODE_YAW] = sp.VELOCITY
    values[sp.ATT_ROLL], values[sp.ATT_PITCH] = roll_deg, pitch_deg
    values[sp.RATE_YAW] = -yawrate_deg
    values[sp.THRUST] = 0.0 if thrust < LEGACY_THRUST_MIN else min(float(thrust), LEGACY_THRUST_MAX)
    return modes, values
