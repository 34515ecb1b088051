"""The 15-agent leader-follower network of thesis section 4.4 stepped in-process, arrays over agents.

Agents are the DT dynamic unicycles (3.11) stepped in world coordinates: the handle point moves by
T_s R_psi^T [v_n, v_t], the heading by T_s v_t / d, the body velocities by T_s B_g u (the Euler step of
(3.10), so (3.11) to first order in T_s without its rotated frame's dependence on the world origin).
Controllers see body-frame errors R_psi e (Figure 3.3) and are scheduled on each agent's own v_t,
held to their range and rate bound; the coupled one is the synthesis on the TRACKING modal plant,
whose rotation acts on the tracking error as the network's does (cfswarm.lpv.formation_design).
The virtual leader tracks its path with the local controller (4.23) and is not repelled by
obstacles; followers are, by the potential of cfswarm.formation.obstacles.

Separated design (Figure 4.2): the information flow filter F (4.22) runs on the virtual references
alone, p_i = F e_i with e = L (h - p(k-1)), the leader's entry its position; the local controller
tracks p_i. Coupled design (Figure 4.4): K_C(rho) takes [e_f; e_t] with e_f = L (h - J p) and
e_t = J p - y and returns [p; u_t]; its p leaves the body frame as increments, so a turning agent
does not swing its absolute reference about the world origin.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from cfswarm.formation.obstacles import Obstacles
from cfswarm.lpv.gridded_controller import PolytopicController
from cfswarm.lpv.parameters import UnicycleConstants
from cfswarm.lpv.scheduling import SchedulingRange
from cfswarm.lpv.state_space import StateSpace

COUPLED, SEPARATED = "coupled", "separated"
DESIGNS = (COUPLED, SEPARATED)


@dataclass(frozen=True)
class NetworkDesign:
    """What one design's network needs: the controllers, the Laplacian (N, N), offsets h (N, 2), the leader and agent constants."""

    design: str
    local: PolytopicController  # (4.23): body-frame tracking error (2) -> [f, tau] (2)
    coupled: PolytopicController | None  # (4.24): [e_f; e_t] (4) -> [p; u_t] (4)
    information_filter: StateSpace | None  # F of (4.22), one channel, used as F I_2
    prefilter: StateSpace | None  # J of (4.2), two channels
    laplacian: np.ndarray
    offsets: np.ndarray
    leader: int
    constants: UnicycleConstants
    sample_time: float


class NetworkState(NamedTuple):
    """The network between two samples; every array is over agents (first axis N)."""

    position: np.ndarray  # (N, 2) handle points, world (m)
    heading: np.ndarray  # (N,) psi (rad)
    body_velocity: np.ndarray  # (N, 2) [v_n, v_t] (m/s)
    schedule: np.ndarray  # (N,) rho, v_t held to the controllers' range and rate bound
    local_state: np.ndarray  # (N, n_g) local controller states (the leader's, and the followers' when separated)
    coupled_state: np.ndarray  # (N, n_c) coupled controller states (zeros when separated)
    virtual: np.ndarray  # (N, 2) virtual references p in the world (leader: its position)
    virtual_body: np.ndarray  # (N, 2) the coupled controller's last body-frame p output
    filter_state: np.ndarray  # (N, 2, n_F) information flow filter states per axis, or J's (N, 2) when coupled
    inputs: np.ndarray  # (N, 2) last [f, tau]


class StepOutput(NamedTuple):
    """What one sample produced besides the next state: the formation error on actual positions (N, 2), the repulsion (N, 2)."""

    formation_error: np.ndarray
    repulsion: np.ndarray
    reference: np.ndarray  # (N, 2) the reference each agent tracks: J p (coupled) or p (separated); the leader's path point
    inputs: np.ndarray  # (N, 2) [f, tau] applied, repulsion included


def rotation(heading: np.ndarray) -> np.ndarray:
    """(N, 2, 2) R_psi of (3.4), world -> body."""
    cos, sin = np.cos(heading), np.sin(heading)
    return np.stack([np.stack([cos, sin], axis=-1), np.stack([-sin, cos], axis=-1)], axis=-2)


def to_body(heading: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """(N, 2) world vectors in each agent's body frame."""
    return np.einsum("kij,kj->ki", rotation(heading), vectors)


def to_world(heading: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """(N, 2) body-frame vectors in the world."""
    return np.einsum("kji,kj->ki", rotation(heading), vectors)


def formation_error(laplacian: np.ndarray, offsets: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """(N, 2) e_i = sum_j a_ij ((y_j - h_j) - (y_i - h_i)) = -(L (y - h))_i, Figure 4.9's error per agent (zero for the leader)."""
    return -(laplacian @ (positions - offsets))


def controller_step(controller: PolytopicController, states: np.ndarray, errors: np.ndarray,
                    schedule: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outputs C x + D e (N, n_u) and next states A x + B e (N, n) of N copies of a polytopic controller at rho (N,).

    K(rho) = sum_v alpha_v(rho) K_v (Algorithm 1, step 3) is linear in its vertex matrices, so each
    vertex runs on every agent and the results are mixed by each agent's convex coordinates.
    """
    alpha = controller.scheduling.convex_coordinates(np.broadcast_to(schedule, states.shape[:1]))  # (N, V)
    outputs = np.zeros((states.shape[0], controller.C.shape[1]))
    following = np.zeros_like(states)
    for v in range(alpha.shape[1]):  # the polytope's vertices (two for one parameter), not agents
        weight = alpha[:, v : v + 1]
        outputs += weight * (states @ controller.C[v].T + errors @ controller.D[v].T)
        following += weight * (states @ controller.A[v].T + errors @ controller.B[v].T)
    return outputs, following


class FormationNetwork:
    """N agents, one design, one obstacle field; `step(path_point)` advances every agent one sample T_s."""

    def __init__(self, design: NetworkDesign, obstacles: Obstacles, positions: np.ndarray, headings: np.ndarray):
        if design.design not in DESIGNS:
            raise ValueError(f"unknown design {design.design!r} (known: {', '.join(DESIGNS)})")
        self.design = design
        self.obstacles = obstacles
        n = positions.shape[0]
        self.followers = np.ones(n, dtype=bool)
        self.followers[design.leader] = False
        c = design.constants
        self.input_scale = np.array([c.mass_kg, c.yaw_inertia_kg_m2 / c.handle_distance_m])  # body acceleration -> [f, tau]
        n_c = design.coupled.A.shape[1] if design.coupled is not None else 0
        if design.design == COUPLED:
            j = design.prefilter
            dc_state = np.linalg.solve(np.eye(2) - j.A, j.B)  # J's state at rest on a constant input (DC gain 1)
            filter_state = positions @ dc_state.T
        else:
            filter_state = np.zeros((n, 2, design.information_filter.n_states))
        self.state = NetworkState(
            position=np.asarray(positions, dtype=float).copy(),
            heading=np.asarray(headings, dtype=float).copy(),
            body_velocity=np.zeros((n, 2)),
            schedule=np.zeros(n),
            local_state=np.zeros((n, design.local.A.shape[1])),
            coupled_state=np.zeros((n, n_c)),
            virtual=np.asarray(positions, dtype=float).copy(),
            virtual_body=np.zeros((n, 2)),
            filter_state=filter_state,
            inputs=np.zeros((n, 2)),
        )

    @property
    def scheduling(self) -> SchedulingRange:
        return self.design.local.scheduling

    def step(self, path_point: np.ndarray, measured: np.ndarray) -> StepOutput:
        """One sample: controllers from the measured handle points (N, 2), the leader towards path_point (2,), then the plant."""
        d, s = self.design, self.state
        followers = self.followers
        if d.design == COUPLED:
            reference, virtual, virtual_body, filter_state, coupled_state, follower_inputs = self._coupled(measured)
        else:
            virtual, filter_state = self._separated(measured)
            reference, virtual_body, coupled_state, follower_inputs = virtual, s.virtual_body, s.coupled_state, None
        reference = reference.copy()
        reference[d.leader] = path_point
        local_errors = to_body(s.heading, reference - measured)
        inputs, local_state = controller_step(d.local, s.local_state, local_errors, s.schedule)
        if follower_inputs is not None:
            inputs = np.where(followers[:, None], follower_inputs, inputs)
            local_state = np.where(followers[:, None], 0.0, local_state)
        repulsion = self.obstacles.repulsion(measured) * followers[:, None]  # (N, 2) m/s^2, world; the leader crosses
        inputs = inputs + self.input_scale * to_body(s.heading, repulsion)
        self.state = self._plant(inputs, local_state, coupled_state, virtual, virtual_body, filter_state)
        return StepOutput(formation_error(d.laplacian, d.offsets, s.position), repulsion, reference, inputs)

    def _separated(self, measured: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Information flow filter (Figure 4.2): e = L (h - p(k-1)), the leader's p its position; p = F e per axis.

        Returns the virtual references p (N, 2) and the filter's next states (N, 2, n_F).
        """
        d, s = self.design, self.state
        shared = np.where(self.followers[:, None], s.virtual, measured)
        errors = formation_error(d.laplacian, d.offsets, shared)  # (N, 2)
        f = d.information_filter
        virtual = np.einsum("j,kaj->ka", f.C[0], s.filter_state) + f.D[0, 0] * errors
        filter_state = np.einsum("ij,kaj->kai", f.A, s.filter_state) + errors[:, :, None] * f.B[:, 0]
        virtual = np.where(self.followers[:, None], virtual, measured)
        return virtual, filter_state

    def _coupled(self, measured: np.ndarray) -> tuple[np.ndarray, ...]:
        """Coupled controller (Figure 4.4): [e_f; e_t] in the body frame -> [p; u_t]; J p the reference each follower tracks.

        Returns J p (N, 2), the next p (N, 2) and its body-frame output (N, 2), J's and the controller's next
        states, and the followers' u_t (N, 2).
        """
        d, s = self.design, self.state
        j = d.prefilter
        filtered = s.filter_state @ j.C.T  # (N, 2) J p, strictly proper: from p up to the last sample
        shared = np.where(self.followers[:, None], filtered, measured)
        errors = np.concatenate([to_body(s.heading, formation_error(d.laplacian, d.offsets, shared)),
                                 to_body(s.heading, filtered - measured)], axis=1)  # (N, 4)
        outputs, coupled_state = controller_step(d.coupled, s.coupled_state, errors, s.schedule)
        virtual_body = outputs[:, :2]
        virtual = s.virtual + to_world(s.heading, virtual_body - s.virtual_body)
        virtual = np.where(self.followers[:, None], virtual, measured)
        coupled_state = np.where(self.followers[:, None], coupled_state, 0.0)
        filter_state = s.filter_state @ j.A.T + virtual @ j.B.T
        return filtered, virtual, virtual_body, filter_state, coupled_state, outputs[:, 2:]

    def _plant(self, inputs: np.ndarray, local_state: np.ndarray, coupled_state: np.ndarray, virtual: np.ndarray,
               virtual_body: np.ndarray, filter_state: np.ndarray) -> NetworkState:
        """The agents' Euler step of (3.10) at T_s, in world coordinates, and the schedule's admissible step."""
        s, c, h = self.state, self.design.constants, self.design.sample_time
        position = s.position + h * to_world(s.heading, s.body_velocity)
        heading = s.heading + h * s.body_velocity[:, 1] / c.handle_distance_m
        body_velocity = s.body_velocity + h * inputs / self.input_scale
        schedule = self.scheduling.admissible_step(s.schedule, body_velocity[:, 1], h)
        return NetworkState(position, heading, body_velocity, schedule, local_state, coupled_state, virtual,
                            virtual_body, filter_state, inputs)
