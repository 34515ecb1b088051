"""The arrays that cross the transport boundary each control tick: measured state in, references out."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np


@dataclass(frozen=True)
class SwarmState:
    """What the ground station knows about N drones at time t (world frame, z up, SI units).

    positions, velocities: (N, 3) onboard estimates; valid: (N,) False where a drone's
    state is missing, stale or non-finite; psi: (N,) field value measured at each drone
    (filled by the ground station's field sensor, NaN until then); true_positions:
    (N, 3) ground truth, only in simulation; true_attitudes: (N, 4) the true attitudes as unit
    quaternions (x, y, z, w), body (x forward, z up) to world, only in simulation, NaN rows
    where a model has none (the point mass).
    """

    t: float
    positions: np.ndarray
    velocities: np.ndarray
    valid: np.ndarray
    psi: np.ndarray | None = None
    true_positions: np.ndarray | None = None
    age: np.ndarray | None = None
    true_attitudes: np.ndarray | None = None

    @property
    def n_agents(self) -> int:
        return int(self.positions.shape[0])

    def with_psi(self, psi: np.ndarray) -> "SwarmState":
        return replace(self, psi=psi)


@dataclass(frozen=True)
class References:
    """Full-state references for N drones: position, velocity, acceleration, each (N, 3)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def n_agents(self) -> int:
        return int(self.position.shape[0])

    @staticmethod
    def hold(positions: np.ndarray) -> "References":
        """References that hold each drone at the given positions (N, 3) with zero motion."""
        zeros = np.zeros_like(positions, dtype=float)
        return References(np.asarray(positions, dtype=float).copy(), zeros, zeros.copy())


@dataclass(frozen=True)
class LinkHealth:
    """Per-drone link and power health: battery (V), link up, latency p95 (s), packet loss (0..1)."""

    battery_v: np.ndarray
    link_ok: np.ndarray
    latency_p95_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    packet_loss: np.ndarray = field(default_factory=lambda: np.zeros(0))
