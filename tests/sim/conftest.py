"""Shared helpers for the simulated-Crazyflie tests: noise-free swarms and a flight that has taken off."""

from __future__ import annotations

import numpy as np
import pytest

from sim.swarm import CrazyflieSwarm


def quiet_swarm(n: int = 1, seed: int = 7, starts: np.ndarray | None = None) -> CrazyflieSwarm:
    """A swarm without LPS or IMU noise, drones resting 1 m apart on the floor."""
    if starts is None:
        starts = np.column_stack([1.0 + np.arange(n), np.full(n, 1.0), np.zeros(n)])
    return CrazyflieSwarm(n, starts, np.random.default_rng(seed), lps_noise=False, imu_noise=False)


def hovering_swarm(n: int = 1, height: float = 0.5, settle_s: float = 6.0) -> CrazyflieSwarm:
    """A quiet swarm that took off with the high-level commander and hovered settle_s seconds."""
    swarm = quiet_swarm(n)
    swarm.step(0.5)
    for i in range(n):
        assert swarm.hl_takeoff(i, height, 0.0, True, 2.0) == 0
    swarm.step(2.0 + settle_s)
    return swarm


@pytest.fixture
def swarm() -> CrazyflieSwarm:
    return quiet_swarm()
