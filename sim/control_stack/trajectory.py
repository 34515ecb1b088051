"""Smooth rest-to-rest segments like the firmware planner's: 7th-order, zero velocity, acceleration and jerk at both ends."""

from __future__ import annotations

import numpy as np


def smooth_step(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, first and second derivative of 35s^4 - 84s^5 + 70s^6 - 20s^7 for s in [0, 1] (clipped)."""
    s = np.clip(s, 0.0, 1.0)
    pos = s**4 * (35.0 - 84.0 * s + 70.0 * s**2 - 20.0 * s**3)
    vel = s**3 * (140.0 - 420.0 * s + 420.0 * s**2 - 140.0 * s**3)
    acc = s**2 * (420.0 - 1680.0 * s + 2100.0 * s**2 - 840.0 * s**3)
    return pos, vel, acc


class Segments:
    """One rest-to-rest segment per agent from start (N, 3) to goal (N, 3) over duration (N,), from t0 (N,)."""

    def __init__(self, n: int):
        self.start = np.zeros((n, 3))
        self.goal = np.zeros((n, 3))
        self.t0 = np.zeros(n)
        self.duration = np.ones(n)

    def plan(self, mask: np.ndarray, t: float, start: np.ndarray, goal: np.ndarray, duration: float) -> None:
        self.start[mask] = start[mask]
        self.goal[mask] = goal[mask]
        self.t0[mask] = t
        self.duration[mask] = duration

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration (N, 3) at time t, and (N,) True where the segment is finished."""
        s = (t - self.t0) / self.duration
        pos, vel, acc = smooth_step(s)
        span = self.goal - self.start
        return (
            self.start + pos[:, None] * span,
            vel[:, None] * span / self.duration[:, None],
            acc[:, None] * span / self.duration[:, None] ** 2,
            s >= 1.0,
        )
