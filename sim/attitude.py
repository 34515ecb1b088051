"""Quaternion and Euler-angle helpers over drones (quaternions are xyzw, the firmware's q0..q3 order)."""

from __future__ import annotations

import numpy as np

from sim.compiled import kernel


@kernel
def quaternion_to_rpy(q):
    """Roll, pitch, yaw (rad, ZYX, math signs) (N,3) of unit quaternions q (N,4 xyzw)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((q.shape[0], 3))
    out[:, 0] = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    out[:, 1] = np.arcsin(np.minimum(np.maximum(2.0 * (w * y - z * x), -1.0), 1.0))
    out[:, 2] = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return out


@kernel
def rpy_to_quaternion(rpy):
    """Unit quaternions (N,4 xyzw) of roll, pitch, yaw (rad, ZYX, math signs) (N,3)."""
    cr, sr = np.cos(0.5 * rpy[:, 0]), np.sin(0.5 * rpy[:, 0])
    cp, sp = np.cos(0.5 * rpy[:, 1]), np.sin(0.5 * rpy[:, 1])
    cy, sy = np.cos(0.5 * rpy[:, 2]), np.sin(0.5 * rpy[:, 2])
    q = np.empty((rpy.shape[0], 4))
    q[:, 0] = sr * cp * cy - cr * sp * sy
    q[:, 1] = cr * sp * cy + sr * cp * sy
    q[:, 2] = cr * cp * sy - sr * sp * cy
    q[:, 3] = cr * cp * cy + sr * sp * sy
    return q


@kernel
def rotation_matrices(q):
    """Body-to-world rotation matrices (N,3,3) of unit quaternions q (N,4 xyzw)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = np.empty((q.shape[0], 3, 3))
    r[:, 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[:, 0, 1] = 2.0 * (x * y - z * w)
    r[:, 0, 2] = 2.0 * (x * z + y * w)
    r[:, 1, 0] = 2.0 * (x * y + z * w)
    r[:, 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[:, 1, 2] = 2.0 * (y * z - x * w)
    r[:, 2, 0] = 2.0 * (x * z - y * w)
    r[:, 2, 1] = 2.0 * (y * z + x * w)
    r[:, 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return r


def firmware_rpy_deg(q: np.ndarray) -> np.ndarray:
    """(N,3) roll, pitch, yaw in degrees as the firmware reports them: pitch negated (legacy CF2 sign)."""
    rpy = np.degrees(quaternion_to_rpy(np.ascontiguousarray(q)))
    rpy[:, 1] = -rpy[:, 1]
    return rpy


def wrap_degrees(angle):
    """Angle(s) in degrees wrapped to [-180, 180), as the firmware's capAngle does."""
    return (angle + 180.0) % 360.0 - 180.0
