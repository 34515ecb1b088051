"""Fault injection from cfswarm.sim_config.FaultPlan: packet loss and latency, LPS outages, lost drones.

Every random draw comes from the Generator handed in, so a fault plan and a seed replay exactly.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from cfswarm.sim_config import FaultPlan

DRONE_LOSS_KINDS = ("link", "power")


class FaultError(ValueError):
    """A fault plan that cannot apply to this swarm (an agent index out of range, an unknown loss kind)."""


class FaultInjector:
    """The fault plan for n drones, asked each step which faults are active."""

    def __init__(self, plan: FaultPlan, n: int, rng: np.random.Generator):
        for loss in plan.drone_lost:
            if not 0 <= loss.agent < n:
                raise FaultError(f"fault plan loses agent {loss.agent}, but the swarm has agents 0..{n - 1}; fix [sim.faults]")
            if loss.kind not in DRONE_LOSS_KINDS:
                raise FaultError(f"drone loss kind {loss.kind!r} is unknown; use 'link' or 'power'")
        self.plan = plan
        self.n = n
        self.rng = rng
        self._loss_agents = np.array([loss.agent for loss in plan.drone_lost], dtype=int)
        self._loss_times = np.array([loss.t for loss in plan.drone_lost], dtype=float)
        self._loss_power = np.array([loss.kind == "power" for loss in plan.drone_lost], dtype=bool)
        self._applied = np.zeros(len(plan.drone_lost), dtype=bool)  # (L,) losses already reported by lost()
        self._pending = bool(plan.drone_lost)
        self.lps_outage_windows = np.array(plan.lps_outages, dtype=float).reshape(-1, 2)  # (W, 2) [start, end) s, every drone
        self._none = np.zeros(n, dtype=bool)

    def pending(self) -> bool:
        """Whether a drone loss of the plan has not been reported by lost() yet."""
        return self._pending

    def lost(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """((N,) link lost, (N,) power lost) by time t."""
        if self._loss_times.size == 0:
            return self._none, self._none
        due = self._loss_times <= t
        self._applied |= due
        self._pending = not self._applied.all()
        link = np.zeros(self.n, dtype=bool)
        power = np.zeros(self.n, dtype=bool)
        link[self._loss_agents[due & ~self._loss_power]] = True
        power[self._loss_agents[due & self._loss_power]] = True
        return link | power, power

    def setpoints_delivered(self, mask: np.ndarray) -> np.ndarray:
        """mask with the setpoint packets that the radio loses removed (probability setpoint_loss each)."""
        if self.plan.setpoint_loss <= 0.0:
            return mask
        return mask & (self.rng.random(self.n) >= self.plan.setpoint_loss)

    def telemetry_received(self) -> np.ndarray:
        """(N,) True where this round of telemetry arrives (probability 1 - telemetry_loss each)."""
        if self.plan.telemetry_loss <= 0.0:
            return np.ones(self.n, dtype=bool)
        return self.rng.random(self.n) >= self.plan.telemetry_loss


class DelayLine:
    """Items released `latency_s` after they were put in, in order (a radio link's one-way latency)."""

    def __init__(self, latency_s: float):
        self.latency_s = latency_s
        self._queue: deque[tuple[float, object]] = deque()

    def put(self, t: float, item: object) -> None:
        self._queue.append((t + self.latency_s, item))

    def next_due(self) -> float | None:
        """Release time of the oldest item, or None when empty."""
        return self._queue[0][0] if self._queue else None

    def pop_due(self, t: float) -> list[object]:
        """Every item whose release time is <= t, oldest first."""
        released = []
        while self._queue and self._queue[0][0] <= t + 1e-12:
            released.append(self._queue.popleft()[1])
        return released
