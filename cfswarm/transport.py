"""The one interface between the mission runner and any swarm backend (sim, cflib, replay).

The runner never asks which backend it has: it connects, configures, takes off, then each
tick reads `states()`, `send()`s references and `advance()`s flight time, and always ends
with `land()` or `emergency_stop()`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping

import numpy as np

from cfswarm.swarm_state import LinkHealth, References, SwarmState
from firmware_params import AnchorLayout


class TransportError(RuntimeError):
    """A backend failure a pilot must hear about: a connect timeout, a lost link, a refused param."""


class Transport(ABC):
    """A swarm of N drones behind one interface; times in seconds, SI units, world frame z up."""

    n_agents: int
    is_simulated: bool = False

    @abstractmethod
    def connect(self, timeout_s: float = 10.0) -> None:
        """Open links to every drone; raise TransportError naming the drones that did not answer."""

    @abstractmethod
    def configure(self, params: Mapping[str, float], anchors: AnchorLayout | None) -> None:
        """Write params (verified by read-back) and anchor positions, then reset the estimator."""

    @abstractmethod
    def estimator_converged(self) -> np.ndarray:
        """(N,) True where the onboard position estimate has settled (Kalman variances small and steady)."""

    @abstractmethod
    def health(self) -> LinkHealth:
        """Battery voltage and link statistics per drone."""

    @abstractmethod
    def takeoff(self, height_m: float, duration_s: float) -> None:
        """High-level takeoff of every drone to an absolute height; returns at once."""

    @abstractmethod
    def land(self, duration_s: float, mask: np.ndarray | None = None) -> None:
        """Hand back to the high-level commander and land the drones in mask (default: all)."""

    @abstractmethod
    def states(self) -> SwarmState:
        """The latest measured state of every drone (psi left to the ground station's field sensor)."""

    @abstractmethod
    def send(self, references: References, mask: np.ndarray | None = None) -> None:
        """Stream full-state setpoints (position, velocity, acceleration) to the drones in mask."""

    @abstractmethod
    def flying(self) -> np.ndarray:
        """(N,) True while a drone's motors run (supervisor 'flying')."""

    @abstractmethod
    def advance(self, dt: float) -> float:
        """Let dt seconds of flight time pass (a lockstep sim steps, a real link sleeps); returns the new time."""

    @abstractmethod
    def emergency_stop(self, mask: np.ndarray | None = None) -> None:
        """Cut the motors of the drones in mask (default: all) at once; latches in the firmware."""

    @abstractmethod
    def close(self) -> None:
        """Release links and threads; safe to call twice."""

    def __enter__(self) -> "Transport":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
