"""Scheduling parameters: their ranges and rate bounds, synthesis grids, polytope vertices, Lyapunov bases."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SchedulingRange:
    """One scheduling parameter rho in [low, high] with |d rho/dt| <= rate_bound, the sets P (2.4) and X (2.5)."""

    name: str
    low: float
    high: float
    rate_bound: float = 0.0

    def __post_init__(self) -> None:
        if not self.high > self.low:
            raise ValueError(f"scheduling range of {self.name}: high ({self.high}) must exceed low ({self.low})")
        if self.rate_bound < 0:
            raise ValueError(f"scheduling range of {self.name}: the rate bound must be >= 0, got {self.rate_bound}")

    def grid(self, points: int) -> np.ndarray:
        """(points,) equally spaced grid over [low, high], the gridding representation of section 2.3."""
        if points < 2:
            raise ValueError(f"a grid over {self.name} needs at least 2 points, got {points}")
        return np.linspace(self.low, self.high, points)

    def vertices(self) -> np.ndarray:
        """(2,) the vertices of the interval, the polytope (2.9) of one parameter."""
        return np.array([self.low, self.high])

    def rate_vertices(self) -> np.ndarray:
        """(2,) or (1,) the extreme rates -rate_bound, +rate_bound (one zero rate when the bound is 0)."""
        return np.array([-self.rate_bound, self.rate_bound]) if self.rate_bound > 0 else np.zeros(1)

    def admissible_step(self, schedule: np.ndarray, measured: np.ndarray, dt: float) -> np.ndarray:
        """(K,) the scheduling signal one step dt later, moved towards measured (K,) within the range and the rate bound.

        A first-order filter of time constant (high - low) / rate_bound on the clipped measurement:
        from any point of [low, high] it never moves faster than rate_bound nor leaves the range, so
        a controller synthesised for the sets P (2.4) and X (2.5) is always run inside them.
        """
        return schedule + self.filter_gain(dt) * (np.clip(measured, self.low, self.high) - schedule)

    def filter_gain(self, dt: float) -> float:
        """The share of the way to the clipped measurement that `admissible_step` moves in dt: at most rate_bound dt."""
        return min(1.0, dt * self.rate_bound / (self.high - self.low))

    def convex_coordinates(self, rho: np.ndarray) -> np.ndarray:
        """(K, 2) coordinates alpha with rho = alpha_0 low + alpha_1 high, alpha >= 0, sum 1 (2.9); rho: (K,) clipped to the range."""
        share = (np.clip(rho, self.low, self.high) - self.low) / (self.high - self.low)
        return np.stack([1.0 - share, share], axis=-1)

    def interpolation_weights(self, grid: np.ndarray, rho: np.ndarray) -> np.ndarray:
        """(K, G) linear interpolation weights of rho: (K,) between the grid points (G,), clipped to the range."""
        rho = np.clip(np.asarray(rho, dtype=float), grid[0], grid[-1])
        upper = np.clip(np.searchsorted(grid, rho, side="right"), 1, grid.size - 1)
        lower = upper - 1
        share = (rho - grid[lower]) / (grid[upper] - grid[lower])
        weights = np.zeros((rho.size, grid.size))
        rows = np.arange(rho.size)
        weights[rows, lower] = 1.0 - share
        weights[rows, upper] += share
        return weights


@dataclass(frozen=True)
class PolynomialBasis:
    """Basis functions f_k(rho) = rho^k, k = 0..degree, of a parameter-dependent Lyapunov matrix X(rho) = sum f_k X_k."""

    degree: int

    def values(self, rho: float) -> np.ndarray:
        """(degree + 1,) f_k(rho)."""
        return rho ** np.arange(self.degree + 1, dtype=float)

    def derivatives(self, rho: float) -> np.ndarray:
        """(degree + 1,) d f_k / d rho, for the rate term sum(rho_dot dX/drho) of Theorem 2.1."""
        k = np.arange(self.degree + 1, dtype=float)
        return np.where(k > 0, k * rho ** np.maximum(k - 1, 0), 0.0)
