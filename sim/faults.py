"""Fault injection from cfswarm.sim_config.FaultPlan: packet loss and latency, LPS outages, lost drones, and the
preflight failures cfswarm doctor looks for (an old release, no Loco deck, silent anchors, params that differ).

Every random draw comes from the Generator handed in, so a fault plan and a seed replay exactly.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from cfswarm.sim_config import FaultPlan

DRONE_LOSS_KINDS = ("link", "power")
LOCO_DECK_PARAMS = ("deck.bcLoco", "deck.bcDWM1000")  # locodeck.c: 1 when the deck driver found the deck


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


def apply_boot_faults(plan: FaultPlan, params: object, lps: object) -> None:
    """The drones as they boot under the plan: params with other values, no Loco deck, anchors that never transmit.

    A drone without its Loco deck hears no anchor at all; a silent anchor (unpowered, or on another
    channel) never sends, so no tag pairs its packets and no drone's LOCO2 memory lists it.
    """
    for name, value in plan.param_values:
        for drone in range(params.n):
            params.set(drone, name, value)
    silent = list(plan.anchors_silent)
    if not plan.loco_deck:
        for name in LOCO_DECK_PARAMS:
            for drone in range(params.n):
                params.set_internal(drone, name, 0)
        silent = list(lps.anchors.ids)
    for anchor_id in silent:
        if anchor_id not in lps.anchors.ids:
            raise FaultError(f"fault plan silences anchor {anchor_id}, which the installation lacks; fix [sim.faults] anchors_silent")
        lps.next_tx[list(lps.anchors.ids).index(anchor_id)] = np.inf


def present_release(firmware: object, release: str | None) -> None:
    """Every drone reports `release` (a [sim.faults] firmware_version, None: the emulated one) in its platform
    version answer and its boot banner."""
    if release is None:
        return
    from sim.crtp_services import crtp
    from sim.crtp_services.console import FLASH_KB, banner
    from sim.crtp_services.platform import DEVICE_TYPE_NAME

    firmware.router.services[crtp.PORT_PLATFORM].release = release.encode()
    params = firmware.swarm.params
    firmware.console.banners = [
        banner(DEVICE_TYPE_NAME.decode(), release, tuple(params.get(d, f"cpu.id{k}") for k in range(3)), FLASH_KB)
        for d in range(firmware.n_drones)
    ]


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
