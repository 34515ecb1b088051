"""Helpers for the fault matrix: short SIL missions with injected faults and the safety invariants they must keep."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfswarm.backend import open_simulated
from cfswarm.mission import BUILTIN_DIR, Mission, parse_mission
from cfswarm.record import read
from cfswarm.runner import FlightResult
from cfswarm.simulated_flight import fly_simulated

MIN_TRUE_SEPARATION_M = 0.15
GROUND_Z_M = 0.05
SETTLE_AFTER_S = 3.0  # firmware watchdog (2 s) plus the fall, for drones left to it

FOUR_STARTS = [[3.1, 2.0], [1.05, 2.4], [2.65, 1.22], [1.4, 1.0]]


def short_mission(faults: dict | None = None, agents: list[list[float]] | None = None, flock_s: float = 12.0,
                  seed: int = 5) -> dict:
    """The thesis experiment on simulated Crazyflies, shortened (4 s hold, flock_s of flocking)."""
    raw = tomllib.loads((BUILTIN_DIR / "source-seeking.toml").read_text())
    raw["mission"]["takeoff_hold_s"] = 4.0
    raw["mission"]["duration_s"] = flock_s
    raw["sim"] = {"agent_model": "crazyflie", "seed": seed, "faults": faults or {}}
    if agents is not None:
        raw["agents"] = [{"start": start} for start in agents]
    return raw


@dataclass
class FaultFlight:
    mission: Mission
    result: FlightResult
    record: Path
    final_true: np.ndarray  # (N, 3) after the watchdogs had time to act
    flying_after: np.ndarray  # (N,)


def fly_in_process(raw: dict, record: Path) -> FaultFlight:
    mission = parse_mission(raw, "<fault matrix>", "fault", None)
    transport = open_simulated(mission, realtime=False)
    result = fly_simulated(mission, record, transport=transport)  # left open: the watchdogs act after the flight
    transport.advance(SETTLE_AFTER_S)
    final = transport.states().true_positions
    return FaultFlight(mission, result, record, final, transport.flying())


def assert_flight_was_safe(flight: FaultFlight, arena_tolerance_m: float = 0.0) -> None:
    """The fault matrix invariants on the recorded truth: spacing, arena, ground, readable record.

    arena_tolerance_m allows for drones that take off right at the arena's edge: the high-level
    takeoff climbs above the *estimated* position, which LPS places up to ~0.2 m off near a wall.
    """
    table = read(flight.record)
    n = flight.mission.n_agents
    truth = np.column_stack([table.column(c).to_numpy() for c in ("true_x", "true_y", "true_z")]).reshape(-1, n, 3)
    airborne = truth[:, :, 2] > GROUND_Z_M
    for k in np.flatnonzero(airborne.sum(axis=1) >= 2):
        up = truth[k][airborne[k]]
        gaps = np.linalg.norm(up[:, None] - up[None], axis=-1) + np.eye(up.shape[0]) * 1e9
        assert gaps.min() >= MIN_TRUE_SEPARATION_M, f"two drones {gaps.min():.3f} m apart at tick {k}"
    m = flight.mission
    slack = np.array([arena_tolerance_m, arena_tolerance_m, 0.0]) + 1e-9
    assert np.all(truth >= m.arena_min - slack) and np.all(truth <= m.arena_max + slack), "a drone left the arena"
    assert np.all(flight.final_true[:, 2] < GROUND_Z_M), f"drones still in the air: {flight.final_true[:, 2]}"
    assert not flight.flying_after.any()
    assert table.column("phase").to_pylist()[-1] == "done"
