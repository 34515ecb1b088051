"""Disc obstacles in the plane and the repulsive potential field followers avoid them by (thesis section 4.4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Obstacles:
    """M discs, centers (M, 2) and radii (M,) (m); repulsion within `influence_m` of a disc's edge, capped at `max_accel`.

    The potential U = gain/2 (1/delta - 1/delta_0)^2 of the distance delta to the edge gives the
    acceleration gain (1/delta - 1/delta_0) / delta^2 away from the disc (Khatib's field), zero beyond
    delta_0 = influence_m; delta is floored at `floor_m` so an agent inside a disc is pushed out, not divided by zero.
    """

    centers: np.ndarray
    radii: np.ndarray
    gain: float
    influence_m: float
    max_accel: float
    floor_m: float = 0.05

    def clearance(self, positions: np.ndarray) -> np.ndarray:
        """(N, M) distance from each position (N, 2) to each disc's edge (negative inside)."""
        if self.radii.size == 0:
            return np.full((positions.shape[0], 0), np.inf)
        return np.linalg.norm(positions[:, None, :] - self.centers[None], axis=-1) - self.radii[None]

    def repulsion(self, positions: np.ndarray) -> np.ndarray:
        """(N, 2) the potential's acceleration at each position (m/s^2), the sum over discs, its norm capped at max_accel."""
        if self.radii.size == 0:
            return np.zeros_like(positions)
        away = positions[:, None, :] - self.centers[None]  # (N, M, 2)
        distance = np.linalg.norm(away, axis=-1)
        direction = away / np.maximum(distance, 1e-9)[..., None]
        delta = np.maximum(distance - self.radii[None], self.floor_m)
        magnitude = np.where(delta < self.influence_m, self.gain * (1.0 / delta - 1.0 / self.influence_m) / delta**2, 0.0)
        total = np.einsum("km,kmi->ki", magnitude, direction)
        norm = np.linalg.norm(total, axis=1, keepdims=True)
        return total * np.minimum(1.0, self.max_accel / np.maximum(norm, 1e-12))

    def avoiding(self, positions: np.ndarray) -> np.ndarray:
        """(N,) whether each position is within the potential's reach of some disc."""
        return np.any(self.clearance(positions) < self.influence_m, axis=1)
