"""A synthetic flight for the visualization tests: drones circling a source, as Ticks a runner would emit."""

from __future__ import annotations

import numpy as np

from cfswarm.fields import QuadraticField
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.tick_record import Event, Tick
from firmware_params import load_anchors

ARENA_MIN = np.array([0.0, 0.0, 0.0])
ARENA_MAX = np.array([4.0, 3.0, 2.5])
SOURCE = np.array([2.0, 1.5])
FIELD = QuadraticField(center=SOURCE, weights=np.array([1.0, 2.0]))  # the flight experiment's field
RATE_HZ = 50.0
RING_RADIUS_M = 0.35  # three drones on it sit d = 0.6 m apart, the mission spacing


def viz_arguments(n_agents: int, *, simulated: bool = True, psi_ref: float | None = 1.0) -> dict:
    """Keyword arguments of RerunViz for the synthetic arena, field and anchors."""
    return dict(
        n_agents=n_agents,
        arena_min=ARENA_MIN,
        arena_max=ARENA_MAX,
        anchors=load_anchors(),
        field=FIELD,
        psi_ref=psi_ref,
        sources=SOURCE[None, :],
        mission_name="synthetic",
        simulated=simulated,
    )


def log_flight(viz, ticks) -> None:
    """Feed ticks to a RerunViz as the mission runner does: each event to log_event, then the tick."""
    for tick in ticks:
        for event in tick.events:
            viz.log_event(event)
        viz.log_tick(tick)


def synthetic_ticks(n_agents: int, n_ticks: int, rng: np.random.Generator, *, with_health: bool = True):
    """n_ticks Ticks of n_agents drones circling the source at 0.5 m (radius RING_RADIUS_M), noise from rng.

    The phase is "takeoff" for the first fifth of the ticks and "flock" after; the ticks where a
    phase starts carry its event, as the runner's do, and tick 10 carries a warning for drone 1.
    """
    angles = 2.0 * np.pi * np.arange(n_agents) / n_agents  # (N,)
    for k in range(n_ticks):
        t = k / RATE_HZ
        phase_angle = angles + 0.3 * t
        centre = np.array([SOURCE[0], SOURCE[1], 0.5])
        ring = np.stack([np.cos(phase_angle), np.sin(phase_angle), np.zeros(n_agents)], axis=-1)  # (N, 3)
        tangent = np.stack([-np.sin(phase_angle), np.cos(phase_angle), np.zeros(n_agents)], axis=-1)
        reference = centre + RING_RADIUS_M * ring
        positions = reference + rng.normal(0.0, 0.01, size=(n_agents, 3))
        velocities = 0.3 * RING_RADIUS_M * tangent + rng.normal(0.0, 0.01, size=(n_agents, 3))
        gaps = np.linalg.norm(positions[:, None, :] - positions[None, :, :], axis=-1)  # (N, N)
        adjacency = np.where((gaps > 0.0) & (gaps < 1.2), 1.0 - gaps / 1.2, 0.0)
        true_gradient = FIELD.gradient(positions)
        state = SwarmState(
            t=t,
            positions=positions,
            velocities=velocities,
            valid=np.ones(n_agents, dtype=bool),
            psi=FIELD.value(positions),
            true_positions=positions + rng.normal(0.0, 0.02, size=(n_agents, 3)),
        )
        health = None
        if with_health:
            health = LinkHealth(
                battery_v=np.full(n_agents, 4.1 - 0.001 * k),
                link_ok=np.ones(n_agents, dtype=bool),
                latency_p95_s=np.full(n_agents, 0.01),
                packet_loss=np.full(n_agents, 0.02),
            )
        phase = "takeoff" if k < n_ticks // 5 else "flock"
        events = ()
        if k in (0, n_ticks // 5):
            events = (Event(t, "info", f"phase {phase}"),)
        if k == 10:
            events = (Event(t, "warning", "geofence: speed limited", agent=1),)
        yield Tick(
            t=t,
            phase=phase,
            state=state,
            references=References(reference, 0.3 * RING_RADIUS_M * tangent, -0.09 * RING_RADIUS_M * ring),
            gradient=true_gradient + rng.normal(0.0, 0.05, size=(n_agents, 3)),
            true_gradient=true_gradient,
            adjacency=adjacency,
            lambda2=float(np.sort(np.linalg.eigvalsh(np.diag(adjacency.sum(1)) - adjacency))[1]),
            min_separation=float(np.min(gaps + np.eye(n_agents) * 1e9)),
            health=health,
            events=events,
        )
