"""The ground station's safety supervisor, identical for sim and real drones.

Preflight: nothing takes off unless every drone is connected, converged, inside the arena,
charged and spaced. In flight, every tick: stale or invalid drones are dropped from the flock
(left to their firmware watchdog), references are clamped to the geofence, speed and
acceleration limits, references that would bring two drones closer than the minimum separation
are pushed apart, and anything that cannot be corrected aborts the mission (land everything).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.graph import closest_pair, neighbour_pairs
from cfswarm.mission import SafetyLimits
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.tick_record import Event
from cfswarm.verdict import GEOFENCE_EVENT

SEPARATION_PASSES = 4
POSITION_FIX_TOLERANCE_M = 0.3  # an LPS fix near the arena's edge or on the floor is off by up to ~0.2 m
PREFLIGHT_MARGIN_M = 0.05  # a drone cleared for takeoff stands this far inside the in-flight limit, so that its
# estimate's jitter cannot abort the takeoff's first tick (a fix 0.2996 m under the floor passed, the next read 0.3005)


class SafetyAbort(RuntimeError):
    """A condition that lands the swarm; the message says why, for the pilot and the record."""


@dataclass(frozen=True)
class SafetyVerdict:
    """What the supervisor did this tick: the references to send, the drones to command, and events."""

    references: References
    active: np.ndarray  # (N,) drones still flying in the flock
    events: tuple[Event, ...]
    abort: str | None = None


class SafetySupervisor:
    """Checks and corrects references every tick against the mission's SafetyLimits and the arena."""

    def __init__(self, limits: SafetyLimits, arena_min: np.ndarray, arena_max: np.ndarray, min_agents: int):
        self.limits = limits
        margin = np.array([limits.geofence_margin_m, limits.geofence_margin_m, 0.0])
        self.fence_min = arena_min + margin
        self.fence_max = arena_max - margin
        self.fence_max[2] = arena_max[2] - limits.geofence_margin_m
        self.arena_min = arena_min
        self.arena_max = arena_max
        self.min_agents = min_agents
        self.lost: np.ndarray | None = None
        self.newly_lost = np.zeros(0, dtype=bool)
        self.usable = np.zeros(0, dtype=bool)
        self._intervening: dict[str, np.ndarray] = {}

    def preflight(self, state: SwarmState, health: LinkHealth, converged: np.ndarray) -> list[str]:
        """Every reason not to take off (empty when all is well), one line per problem."""
        problems = []
        for i in np.flatnonzero(~state.valid):
            problems.append(f"drone {i}: no valid state estimate")
        for i in np.flatnonzero(~health.link_ok):
            problems.append(f"drone {i}: link down")
        for i in np.flatnonzero(~converged & state.valid):
            problems.append(f"drone {i}: position estimate has not converged (check the LPS anchors)")
        pos = np.where(state.valid[:, None], state.positions, 0.0)
        slack = POSITION_FIX_TOLERANCE_M - PREFLIGHT_MARGIN_M
        outside = state.valid & np.any((pos < self.arena_min - slack) | (pos > self.arena_max + slack), axis=1)
        for i in np.flatnonzero(outside):
            where = (f"{self.arena_min[2] - pos[i, 2]:.2f} m below the floor" if pos[i, 2] < self.arena_min[2] - slack
                     else f"more than {slack:g} m outside the arena")
            problems.append(f"drone {i}: estimated at {np.round(pos[i], 2).tolist()}, {where}: the LPS fix is poor where "
                            "it stands (check the anchor positions, or start it further from walls and corners)")
        for i in np.flatnonzero(health.battery_v < self.limits.preflight_battery_v):
            problems.append(f"drone {i}: battery {health.battery_v[i]:.2f} V below {self.limits.preflight_battery_v} V")
        valid_pos = pos[state.valid]
        if valid_pos.shape[0] >= 2:
            pairs = neighbour_pairs(valid_pos[:, :2], self.limits.min_separation_m)
            index = np.flatnonzero(state.valid)
            for i, j in pairs:
                problems.append(f"drones {index[i]} and {index[j]} stand closer than {self.limits.min_separation_m} m")
        return problems

    def active_mask(self, state: SwarmState, health: LinkHealth | None) -> np.ndarray:
        """Drones still in the flock: not lost. A drone is lost, for good, once its state is older than
        stale_timeout_s or its link is down; a drone whose state is momentarily invalid stays in the
        flock but is left out of this tick's computations (`usable`)."""
        finite = np.all(np.isfinite(state.positions), axis=1) & np.all(np.isfinite(state.velocities), axis=1)
        self.usable = state.valid & finite
        if state.age is not None:
            gone = state.age > self.limits.stale_timeout_s
        else:
            gone = ~self.usable
        if health is not None:
            gone = gone | ~health.link_ok
        if self.lost is None:
            self.lost = np.zeros(state.n_agents, dtype=bool)
        self.newly_lost = gone & ~self.lost
        self.lost |= gone
        self.usable &= ~self.lost
        return ~self.lost

    def check(self, t: float, references: References, state: SwarmState, health: LinkHealth | None,
              active: np.ndarray) -> SafetyVerdict:
        """Correct the references of one tick (active: this tick's active_mask), or say why the swarm must land."""
        events, abort = self.hazards(t, state, health, active)
        if abort is not None:
            return SafetyVerdict(references, active, events, abort)
        corrected_events = list(events)
        corrected = self._clamp(t, references, active, corrected_events)
        return SafetyVerdict(corrected, active, tuple(corrected_events))

    def hazards(self, t: float, state: SwarmState, health: LinkHealth | None,
                active: np.ndarray) -> tuple[tuple[Event, ...], str | None]:
        """The drones lost this tick (as events) and the first reason to land, if any: too few drones left,
        a drone outside the arena, low battery, two drones too close. Needs no references."""
        events = tuple(
            Event(t, "error", f"drone {i} lost (stale, invalid or no link): left to its firmware watchdog", int(i))
            for i in np.flatnonzero(self.newly_lost)
        )
        if active.sum() < self.min_agents:
            return events, f"only {int(active.sum())} drones left, the mission needs {self.min_agents}"
        pos = np.where(self.usable[:, None], state.positions, 0.0)
        slack = POSITION_FIX_TOLERANCE_M
        outside = self.usable & np.any((pos < self.arena_min - slack) | (pos > self.arena_max + slack), axis=1)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            return events, f"drone {i} left the arena: estimated at {np.round(pos[i], 2).tolist()}"
        if health is not None:
            low = active & (health.battery_v < self.limits.min_battery_v)
            if low.any():
                i = int(np.flatnonzero(low)[0])
                return events, f"drone {i} battery {health.battery_v[i]:.2f} V below {self.limits.min_battery_v} V"
        act = np.flatnonzero(self.usable)
        gaps = closest_pair(pos[act])
        if gaps is not None and gaps[0] < self.limits.min_separation_m * 0.6:
            i, j = act[gaps[1]], act[gaps[2]]
            return events, f"drones {i} and {j} are {gaps[0]:.2f} m apart (limit {self.limits.min_separation_m} m)"
        return events, None

    def _clamp(self, t: float, refs: References, active: np.ndarray, events: list[Event]) -> References:
        position = refs.position.copy()
        velocity = refs.velocity.copy()
        acceleration = refs.acceleration.copy()
        speed = np.linalg.norm(velocity, axis=1)
        fast = active & (speed > self.limits.max_speed_mps * (1.0 + 1e-9))
        if fast.any():
            velocity[fast] *= (self.limits.max_speed_mps / speed[fast])[:, None]
        self._report_onset("speed", fast, t, f"reference speed clamped to {self.limits.max_speed_mps} m/s", events)
        accel = np.linalg.norm(acceleration, axis=1)
        hard = active & (accel > self.limits.max_accel_mps2)
        if hard.any():
            acceleration[hard] *= (self.limits.max_accel_mps2 / accel[hard])[:, None]
        fenced = np.clip(position, self.fence_min, self.fence_max)
        out = active & np.any(fenced != position, axis=1)
        if out.any():
            velocity[out] = np.where(fenced[out] != position[out], 0.0, velocity[out])
            acceleration[out] = np.where(fenced[out] != position[out], 0.0, acceleration[out])
            position = np.where(active[:, None], fenced, position)
        self._report_onset("geofence", out, t, f"{GEOFENCE_EVENT} reference held inside the arena", events)
        pushed = self._separate(position, active)
        self._report_onset("separation", pushed, t, "separation: references pushed apart", events)
        return References(position, velocity, acceleration)

    def _report_onset(self, kind: str, mask: np.ndarray, t: float, text: str, events: list[Event]) -> None:
        """One warning when an intervention starts for a drone, not one per tick while it lasts."""
        previous = self._intervening.get(kind)
        if previous is not None and not mask.any():  # the usual tick: no intervention, nothing starts
            previous[:] = False
            return
        if previous is None:
            previous = np.zeros_like(mask)
        for i in np.flatnonzero(mask & ~previous):
            events.append(Event(t, "warning", f"drone {i}: {text}", int(i)))
        self._intervening[kind] = mask.copy()

    def _separate(self, position: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Push apart (in place) active references closer than the minimum separation; (N,) True where moved."""
        act = np.flatnonzero(active)
        moved = np.zeros(position.shape[0], dtype=bool)
        limit = self.limits.min_separation_m
        for _ in range(SEPARATION_PASSES):
            pairs = neighbour_pairs(position[act], limit)
            if pairs.size == 0:
                break
            i, j = act[pairs[:, 0]], act[pairs[:, 1]]
            diff = position[j] - position[i]
            dist = np.linalg.norm(diff, axis=1, keepdims=True)
            direction = np.where(dist > 1e-9, diff / np.maximum(dist, 1e-9), np.array([1.0, 0.0, 0.0]))
            shift = 0.5 * (limit - dist) * direction
            np.subtract.at(position, i, shift)
            np.add.at(position, j, shift)
            moved[i] = True
            moved[j] = True
        np.clip(position, self.fence_min, self.fence_max, out=position)
        return moved
