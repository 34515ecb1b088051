"""The firmware's setpoint_t as arrays over drones: a mode per axis and the values they refer to.

modes (N, 7) int64 in the order x, y, z, roll, pitch, yaw, quat, each DISABLE, ABS or VELOCITY
(stab_mode_t). values (N, 21): position (m), velocity (m/s), acceleration (m/s^2), attitude
roll/pitch/yaw (deg, firmware pitch sign), attitude rate roll/pitch/yaw (deg/s), quaternion
(xyzw), thrust (motor command units) and the velocity_body flag (1.0 = body-yaw frame).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

DISABLE = 0
ABS = 1
VELOCITY = 2

MODE_X, MODE_Y, MODE_Z, MODE_ROLL, MODE_PITCH, MODE_YAW, MODE_QUAT = range(7)
N_MODES = 7

POS = slice(0, 3)
VEL = slice(3, 6)
ACC = slice(6, 9)
ATT = slice(9, 12)
ATT_RATE = slice(12, 15)
QUAT = slice(15, 19)
POS_X, POS_Y, POS_Z = 0, 1, 2
VEL_X, VEL_Y, VEL_Z = 3, 4, 5
ACC_X, ACC_Y, ACC_Z = 6, 7, 8
ATT_ROLL, ATT_PITCH, ATT_YAW = 9, 10, 11
RATE_ROLL, RATE_PITCH, RATE_YAW = 12, 13, 14
QUAT_X, QUAT_Y, QUAT_Z, QUAT_W = 15, 16, 17, 18
THRUST = 19
VELOCITY_BODY = 20
N_VALUES = 21


class Setpoints(NamedTuple):
    """N drones' setpoints as the controllers take them: modes (N, N_MODES) int64 and values (N, N_VALUES)."""

    modes: np.ndarray
    values: np.ndarray


def null_setpoints(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(modes (N,7), values (N,21)) of the null setpoint: every mode disabled, every value 0, motors off."""
    values = np.zeros((n, N_VALUES))
    values[:, QUAT_W] = 1.0
    return np.zeros((n, N_MODES), dtype=np.int64), values
