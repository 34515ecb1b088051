"""The high-level commander's trajectory planner (planner.c, pptraj.c) over drones: one polynomial segment each.

A segment is a 7th-order polynomial per axis (x, y, z, yaw) in normalised time s = (t - t0) / T,
from a start with given velocity and acceleration (zero jerk) to a goal at rest (zero velocity,
acceleration and jerk), the planner's `piecewise_plan_7th_order_no_jerk`. A linear go-to uses a
straight first-order segment instead. Yaw turns the short way round.
"""

from __future__ import annotations

import numpy as np

DIMS = 4  # x, y, z, yaw

# End conditions at s = 1 for the coefficients c4..c7: p, p', p'', p''' rows.
_END = np.array(
    [
        [1.0, 1.0, 1.0, 1.0],
        [4.0, 5.0, 6.0, 7.0],
        [12.0, 20.0, 30.0, 42.0],
        [24.0, 60.0, 120.0, 210.0],
    ]
)
_END_INVERSE = np.linalg.inv(_END)
_POWERS = np.arange(8)


class Segments:
    """Coefficients (N, 4, 8) of each drone's current segment, its start time t0 (N,) and duration (N,) s."""

    def __init__(self, n: int, starts: np.ndarray):
        self.coefficients = np.zeros((n, DIMS, 8))
        self.coefficients[:, :3, 0] = starts
        self.t0 = np.zeros(n)
        self.duration = np.ones(n)

    def plan(self, mask: np.ndarray, t: float, start: np.ndarray, start_vel: np.ndarray, start_acc: np.ndarray,
             goal: np.ndarray, duration: float, linear: bool = False) -> None:
        """Plan the drones in mask: start/start_vel/start_acc/goal (N,4) as x, y, z, yaw (rad); duration (s)."""
        goal = goal.copy()
        goal[:, 3] = start[:, 3] + (goal[:, 3] - start[:, 3] + np.pi) % (2.0 * np.pi) - np.pi
        coefficients = np.zeros((start.shape[0], DIMS, 8))
        coefficients[:, :, 0] = start
        if linear:
            coefficients[:, :, 1] = goal - start
        else:
            coefficients[:, :, 1] = start_vel * duration
            coefficients[:, :, 2] = start_acc * duration**2 / 2.0
            residual = np.stack(
                [
                    goal - start - coefficients[:, :, 1] - coefficients[:, :, 2],
                    -coefficients[:, :, 1] - 2.0 * coefficients[:, :, 2],
                    -2.0 * coefficients[:, :, 2],
                    np.zeros_like(goal),
                ],
                axis=-1,
            )  # (N, 4 dims, 4 conditions)
            coefficients[:, :, 4:] = residual @ _END_INVERSE.T
        self.coefficients[mask] = coefficients[mask]
        self.t0[mask] = t
        self.duration[mask] = duration

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(position+yaw (N,4), velocity (N,4), acceleration (N,4), finished (N,)) at time t; held at the end."""
        s = np.clip((t - self.t0) / self.duration, 0.0, 1.0)
        finished = t >= self.t0 + self.duration
        powers = s[:, None] ** _POWERS  # (N, 8)
        d1 = np.zeros_like(powers)
        d1[:, 1:] = _POWERS[1:] * powers[:, :-1]
        d2 = np.zeros_like(powers)
        d2[:, 2:] = _POWERS[2:] * (_POWERS[2:] - 1) * powers[:, :-2]
        c = self.coefficients
        position = (c @ powers[:, :, None])[:, :, 0]
        velocity = (c @ d1[:, :, None])[:, :, 0] / self.duration[:, None]
        acceleration = (c @ d2[:, :, None])[:, :, 0] / self.duration[:, None] ** 2
        held = finished[:, None]
        velocity = np.where(held, 0.0, velocity)
        acceleration = np.where(held, 0.0, acceleration)
        return position, velocity, acceleration, finished
