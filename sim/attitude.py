"""The simulated agents' true attitudes as the state contract carries them: unit quaternions (x, y, z, w), body to world.

The world frame is z up and a body frame x forward, z up (a Crazyflie's, a unicycle's; an AUV's
x is its surge axis). The AUV model (3.13) lives in NED with body axes forward, right, down: both
frames are the z-up ones turned half a turn about x, so its attitude is converted here.
"""

from __future__ import annotations

import numpy as np


def heading_quaternions(headings: np.ndarray) -> np.ndarray:
    """(N, 4) level bodies turned by headings (N,) rad about the world's z axis (a planar agent's yaw)."""
    half = 0.5 * np.asarray(headings, dtype=float)
    zeros = np.zeros_like(half)
    return np.column_stack([zeros, zeros, np.sin(half), np.cos(half)])


def world_quaternions_from_ned_euler(attitude: np.ndarray) -> np.ndarray:
    """(N, 4) world-frame attitudes of NED Euler angles (N, 3) [phi, theta, psi] (R_{phi theta psi} of (3.13)).

    R_{phi theta psi} = R_z(psi) R_y(theta) R_x(phi) turns the forward-right-down body into NED;
    its quaternion q_z q_y q_x conjugated by the half turn about x that maps NED onto the world
    frame (and the forward-right-down body onto forward-left-up) keeps x and w and negates y, z.
    """
    half = 0.5 * np.asarray(attitude, dtype=float)
    cr, sr = np.cos(half[:, 0]), np.sin(half[:, 0])
    cp, sp = np.cos(half[:, 1]), np.sin(half[:, 1])
    cy, sy = np.cos(half[:, 2]), np.sin(half[:, 2])
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    w = cr * cp * cy + sr * sp * sy
    return np.column_stack([x, -y, -z, w])
