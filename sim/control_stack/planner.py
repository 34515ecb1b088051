"""The high-level commander's trajectory planner (planner.c, pptraj.c) over drones: one polynomial segment each.

A segment is a 7th-order polynomial per axis (x, y, z, yaw) in normalised time s = (t - t0) / T,
from a start with given velocity and acceleration (zero jerk) to a goal at rest (zero velocity,
acceleration and jerk), the planner's `piecewise_plan_7th_order_no_jerk`. A linear go-to uses a
straight first-order segment instead. Yaw turns the short way round. An uploaded trajectory
(PiecewiseTrajectory) is a sequence of such polynomials in seconds, as cflib encodes them.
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


class PiecewiseTrajectory:
    """An uploaded poly4d trajectory as the planner flies it (pptraj.c piecewise_eval, _reversed).

    Pieces (P, 4, 8) hold coefficients of t in seconds; the time scale stretches every piece;
    the output is rotated about z by `rotation` (rad) and shifted by `shift` (3,). Past its end
    it holds the last point at rest.
    """

    def __init__(self, coefficients: np.ndarray, durations: np.ndarray, t_begin: float, timescale: float,
                 reversed_: bool):
        self.coefficients = coefficients
        self.durations = durations * timescale
        self.timescale = timescale
        self.reversed = reversed_
        self.t_begin = t_begin
        self.shift = np.zeros(3)
        self.rotation = 0.0

    def _raw(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """Untransformed (pos+yaw, vel, acc) (4,) each at time t, and whether the trajectory has ended."""
        elapsed = t - self.t_begin
        total = float(self.durations.sum())
        finished = elapsed > total
        if self.reversed:
            elapsed = total - elapsed
        elapsed = min(max(elapsed, 0.0), total)
        starts = np.concatenate([[0.0], np.cumsum(self.durations)[:-1]])
        piece = int(np.clip(np.searchsorted(starts, elapsed, side="right") - 1, 0, len(self.durations) - 1))
        s = (elapsed - starts[piece]) / self.timescale  # the piece's own time, s
        c = self.coefficients[piece]
        powers = s ** _POWERS
        d1 = np.zeros(8)
        d1[1:] = _POWERS[1:] * powers[:-1]
        d2 = np.zeros(8)
        d2[2:] = _POWERS[2:] * (_POWERS[2:] - 1) * powers[:-2]
        position = c @ powers
        velocity = c @ d1 / self.timescale
        acceleration = c @ d2 / self.timescale**2
        if self.reversed:
            velocity = -velocity
        if finished:
            velocity, acceleration = np.zeros(4), np.zeros(4)
        return position, velocity, acceleration, finished

    def start_point(self) -> np.ndarray:
        """The untransformed (x, y, z, yaw) where the trajectory begins."""
        return self._raw(self.t_begin)[0]

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """(position+yaw (4,), velocity (4,), acceleration (4,), finished) at time t, rotated and shifted."""
        position, velocity, acceleration, finished = self._raw(t)
        cos, sin = np.cos(self.rotation), np.sin(self.rotation)
        rotate = np.array([[cos, -sin], [sin, cos]])
        for vector in (position, velocity, acceleration):
            vector[:2] = rotate @ vector[:2]
        position[:3] += self.shift
        position[3] += self.rotation
        return position, velocity, acceleration, finished
