"""How each agent's body is drawn: its shape by agent model, and its attitude as body axes and a quaternion.

The simulator reports true attitudes as unit quaternions (x, y, z, w), body to world
(cfswarm.swarm_state); the viewer takes quaternions for the body boxes, and the body-frame arrows
are the rotation's columns. A Crazyflie without a true attitude (a real flight) is drawn with the
attitude its reference acceleration commands instead (cfswarm.viz.batch.body_axes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BodyShape:
    """An agent's drawn body: a box of half sizes (3,) m along its body axes, and its body-frame arrows' length (m)."""

    half_sizes: tuple[float, float, float]
    axis_length_m: float


CRAZYFLIE_BODY = BodyShape((0.046, 0.046, 0.012), 0.1)  # a Crazyflie 2.1: 92 mm motor to motor
BODY_SHAPES = {
    "crazyflie": CRAZYFLIE_BODY,
    "point_mass": CRAZYFLIE_BODY,  # the point mass stands in for a Crazyflie
    # the handle-point unicycle of Missions IV-V: a 1 kg cart about 0.3 m across (firmware_params/lpv/unicycle.yaml)
    "unicycle": BodyShape((0.15, 0.1, 0.05), 0.25),
    # the Hippocampus as the solid cylinder of Table 3.1's inertias, long along its surge axis x:
    # radius sqrt(2 I_x / m) = 5.8 cm, length sqrt(12 I_y / m - 3 r^2) = 28 cm
    "auv": BodyShape((0.141, 0.058, 0.058), 0.25),
}


def known_attitudes(quaternions: np.ndarray) -> np.ndarray:
    """(...,) whether each quaternion (..., 4) is an attitude: finite and not zero (NaN marks none)."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(quaternions).all(axis=-1) & (np.abs(quaternions).sum(axis=-1) > 0.0)


def axes_of_quaternions(quaternions: np.ndarray) -> np.ndarray:
    """Body axes (..., 3 axes, 3) in the world of attitudes (..., 4) xyzw, body to world (normalised first).

    Row a is body axis a in world coordinates: column a of the rotation matrix. Where a quaternion
    is not an attitude (see known_attitudes) the axes are NaN.
    """
    known = known_attitudes(quaternions)
    norm = np.linalg.norm(np.where(known[..., None], quaternions, 1.0), axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(np.where(known[..., None], quaternions / norm, np.nan), -1, 0)
    x_axis = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)], axis=-1)
    y_axis = np.stack([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)], axis=-1)
    z_axis = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    return np.stack([x_axis, y_axis, z_axis], axis=-2)


def quaternions_of_axes(axes: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) xyzw, w >= 0, of orthonormal body axes (..., 3 axes, 3): axes_of_quaternions inverted.

    Row k of the candidates is 2 sqrt(s_k) q with s = 4 (x^2, y^2, z^2, w^2) from the trace terms;
    the row of the largest s_k is well conditioned at every attitude, half turns included.
    """
    m = np.swapaxes(axes, -1, -2)  # (..., 3, 3) rotation matrix: the axes as columns
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    squares = np.stack([1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22, 1 + m00 + m11 + m22], axis=-1)
    xy, xz, yz = m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1]
    wx, wy, wz = m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]
    candidates = np.stack([
        np.stack([squares[..., 0], xy, xz, wx], axis=-1),
        np.stack([xy, squares[..., 1], yz, wy], axis=-1),
        np.stack([xz, yz, squares[..., 2], wz], axis=-1),
        np.stack([wx, wy, wz, squares[..., 3]], axis=-1),
    ], axis=-2)  # (..., 4, 4)
    largest = np.argmax(np.nan_to_num(squares, nan=0.0), axis=-1)[..., None, None]
    chosen = np.take_along_axis(candidates, largest, axis=-2)[..., 0, :]
    quaternions = chosen / np.linalg.norm(chosen, axis=-1, keepdims=True)
    return np.where(quaternions[..., 3:] < 0.0, -quaternions, quaternions)
