"""Quaternion and Euler-angle helpers over drones (quaternions are xyzw, the firmware's q0..q3 order)."""

from __future__ import annotations

import numpy as np


def quaternion_to_rpy(q: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (rad, ZYX, math signs) (N,3) of unit quaternions q (N,4 xyzw)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((q.shape[0], 3))
    out[:, 0] = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    out[:, 1] = np.arcsin(np.minimum(np.maximum(2.0 * (w * y - z * x), -1.0), 1.0))
    out[:, 2] = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return out


def firmware_rpy_deg(q: np.ndarray) -> np.ndarray:
    """(N,3) roll, pitch, yaw in degrees as the firmware reports them: pitch negated (legacy CF2 sign)."""
    rpy = np.degrees(quaternion_to_rpy(q))
    rpy[:, 1] = -rpy[:, 1]
    return rpy
