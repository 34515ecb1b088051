"""One formation flight: the mission's network built from the cached controllers, flown sample by sample, recorded.

Seeds vary the agents' starts (each at its offset from the leader's first waypoint plus a uniform
jitter of start_spread_m), their headings (the first leg's direction plus a uniform spread) and,
when position_noise_m > 0, the noise on the positions the controllers measure.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

from cfswarm.formation.mission_file import FormationMission
from cfswarm.formation.network import COUPLED, FormationNetwork, NetworkDesign, NetworkState, StepOutput
from cfswarm.formation.obstacles import Obstacles
from cfswarm.lpv.formation_cache import load_coupled, load_filter, load_local
from cfswarm.lpv.formation_design import TRACKING, FormationDesign, load_formation_design, weight_system
from cfswarm.lpv.gridded_controller import PolytopicController
from cfswarm.lpv.state_space import StateSpace

RECORD_EVERY = 10  # samples between recorded rows: 10 Hz at the agents' T_s = 0.01 s
FORM, FOLLOW, DONE = "form", "follow", "done"


@dataclass(frozen=True)
class FormationTrace:
    """A flight's recorded samples: t (K,), phase (K,), positions (K, N, 2), formation errors (K, N, 2), clearances (K, N)
    to the nearest obstacle, the leader's path point (K, 2), and whether each follower is within an obstacle's reach (K, N)."""

    t: np.ndarray
    phase: np.ndarray
    position: np.ndarray
    formation_error: np.ndarray
    clearance: np.ndarray
    path: np.ndarray
    avoiding: np.ndarray
    leader: int


@cache
def _controllers() -> tuple[FormationDesign, PolytopicController, PolytopicController, StateSpace, StateSpace]:
    """The design file, the local (4.23) and coupled (4.24) controllers from their caches, the filter F and J (once a process).

    The coupled controller is the one designed on the TRACKING modal plant, the frame the network flies in.
    """
    design = load_formation_design()
    return (design, load_local(design).controller, load_coupled(design, rotation=TRACKING).controller,
            load_filter(design).filter, weight_system(design.j, design))


def network_design(mission: FormationMission) -> NetworkDesign:
    """The mission's network: its design's controllers, the Laplacian of its graph, its offsets and leader."""
    design, local, coupled, information_filter, prefilter = _controllers()
    return NetworkDesign(
        design=mission.design, local=local, coupled=coupled if mission.design == COUPLED else None,
        information_filter=information_filter, prefilter=prefilter,
        laplacian=mission.graph.laplacian(), offsets=mission.offsets, leader=mission.leader,
        constants=design.unicycle.dt_constants, sample_time=design.unicycle.sample_time_s,
    )


def initial_conditions(mission: FormationMission, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) starts and (N,) headings drawn from the mission's seed."""
    first_leg = mission.path.waypoints[1] - mission.path.waypoints[0]
    start = mission.path.waypoints[0] + mission.offsets - mission.offsets[mission.leader]
    jitter = rng.uniform(-mission.start_spread_m, mission.start_spread_m, start.shape)
    jitter[mission.leader] = 0.0
    headings = np.arctan2(first_leg[1], first_leg[0]) + rng.uniform(-1.0, 1.0, mission.n_agents) * mission.heading_spread_rad
    return start + jitter, headings


def sample_columns(state: NetworkState, output: StepOutput, obstacles: Obstacles, path_point: np.ndarray) -> dict[str, np.ndarray]:
    """The record's float columns for one sample: the state the sample started from and what its step produced, (N,) each."""
    n = state.position.shape[0]
    clearance = obstacles.clearance(state.position)
    return {
        "x": state.position[:, 0], "y": state.position[:, 1], "heading": state.heading,
        "v_n": state.body_velocity[:, 0], "v_t": state.body_velocity[:, 1],
        "ref_x": output.reference[:, 0], "ref_y": output.reference[:, 1],
        "u_f": output.inputs[:, 0], "u_tau": output.inputs[:, 1],
        "repulsion_x": output.repulsion[:, 0], "repulsion_y": output.repulsion[:, 1],
        "formation_error_x": output.formation_error[:, 0], "formation_error_y": output.formation_error[:, 1],
        "formation_error": np.linalg.norm(output.formation_error, axis=1),
        "clearance": clearance.min(axis=1) if clearance.shape[1] else np.full(n, np.inf),
        "path_x": np.full(n, path_point[0]), "path_y": np.full(n, path_point[1]),
    }


def fly_formation(mission: FormationMission, on_sample: Callable[[float, str, dict], None] | None = None,
                  realtime: bool = False) -> FormationTrace:
    """Fly the mission for its duration; every RECORD_EVERY samples hand (t, phase, columns) to on_sample."""
    rng = np.random.default_rng(mission.seed)
    positions, headings = initial_conditions(mission, rng)
    network = FormationNetwork(network_design(mission), mission.obstacles, positions, headings)
    dt = network.design.sample_time
    samples = int(round(mission.duration_s / dt))
    rows: list[dict[str, np.ndarray]] = []
    times, phases = [], []
    wall_start = time.monotonic()
    for k in range(samples + 1):
        t = k * dt
        path_point = mission.path.point(t)
        measured = network.state.position
        if mission.position_noise_m > 0:
            measured = measured + rng.normal(0.0, mission.position_noise_m, measured.shape)
        before = network.state
        output = network.step(path_point, measured)
        if k % RECORD_EVERY and k != samples:
            continue
        phase = DONE if k == samples else (FORM if t < mission.path.hold_s else FOLLOW)
        row = sample_columns(before, output, mission.obstacles, path_point)
        times.append(t)
        phases.append(phase)
        rows.append(row)
        if on_sample is not None:
            on_sample(t, phase, row)
        if realtime:
            delay = wall_start + t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
    stack = {name: np.stack([row[name] for row in rows]) for name in rows[0]}
    return trace_from_columns(np.array(times), np.array(phases, dtype=object), stack, mission)


def trace_from_columns(t: np.ndarray, phase: np.ndarray, cols: dict[str, np.ndarray],
                       mission: FormationMission) -> FormationTrace:
    """A trace from (K, N) columns, live or read back from a record."""
    followers = np.ones(mission.n_agents, dtype=bool)
    followers[mission.leader] = False
    clearance = cols["clearance"].astype(float)
    return FormationTrace(
        t=t, phase=phase,
        position=np.stack([cols["x"], cols["y"]], axis=-1).astype(float),
        formation_error=np.stack([cols["formation_error_x"], cols["formation_error_y"]], axis=-1).astype(float),
        clearance=clearance,
        path=np.stack([cols["path_x"][:, 0], cols["path_y"][:, 0]], axis=-1).astype(float),
        avoiding=(clearance < mission.obstacles.influence_m) & followers[None, :],
        leader=mission.leader,
    )
