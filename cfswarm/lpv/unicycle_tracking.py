"""N dynamic unicycles (3.1) tracking handle-point references with the gain-scheduled LPV controller (Figure 3.5)."""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.gridded_controller import GriddedController
from cfswarm.lpv.parameters import UnicycleConstants
from cfswarm.lpv.unicycle_model import handle_point, handle_point_velocity, rotation_to_body, unicycle_derivative


class UnicycleTrackingLoop:
    """The physical layer of one unicycle swarm: plant states (N, 5), controller states (N, n_K).

    Each step the handle-point error is turned into the body frame, e~ = R_psi (r - q_d) (the
    orthonormal blocks of Figure 3.3), the controller scheduled on rho = v_t = d omega gives
    [f, tau_psi], and the nonlinear unicycle (3.1) is integrated by RK4 with the input held.
    The controller runs discretised exactly (zero-order hold) at the step `sample_time`.
    """

    def __init__(self, controller: GriddedController, constants: UnicycleConstants, states: np.ndarray, sample_time: float):
        if controller.needs_rate:
            raise ValueError(
                "this controller needs a measurement of d v_t/dt; synthesise it with a constant X (x_basis_degree: 0)"
            )
        self.constants = constants
        self.sampled = controller.sampled(sample_time)
        self.sample_time = sample_time
        self.states = np.asarray(states, dtype=float).copy()  # (N, 5) [q_x, q_y, psi, v_n, omega]
        self.controller_states = np.zeros((self.states.shape[0], self.sampled.n_states))  # (N, n_K)
        self.inputs = np.zeros((self.states.shape[0], 2))  # (N, 2) last [f, tau_psi]

    @staticmethod
    def states_with_handle_at(handle_xy: np.ndarray, headings: np.ndarray, constants: UnicycleConstants) -> np.ndarray:
        """(N, 5) unicycles at rest with heading psi (N,) whose handle points lie at handle_xy (N, 2)."""
        d = constants.handle_distance_m
        centre = handle_xy - d * np.column_stack([np.cos(headings), np.sin(headings)])
        return np.column_stack([centre, headings, np.zeros((headings.size, 2))])

    def scheduling(self) -> np.ndarray:
        """(N,) rho = v_t = d omega, the scheduling parameter of (3.10)."""
        return self.constants.handle_distance_m * self.states[:, 4]

    def handle_positions(self) -> np.ndarray:
        """(N, 2) world positions of the handle points."""
        return handle_point(self.states, self.constants)

    def handle_velocities(self) -> np.ndarray:
        """(N, 2) world velocities of the handle points."""
        return handle_point_velocity(self.states, self.constants)

    def step(self, references: np.ndarray, active: np.ndarray) -> None:
        """Advance every unicycle by one sample towards references (N, 2); inactive ones (N,) brake to rest and reset."""
        rho = self.scheduling()
        errors = np.einsum("kij,kj->ki", rotation_to_body(self.states[:, 2]), references - self.handle_positions())
        inputs, self.controller_states = self.sampled.step(self.controller_states, errors, rho)
        inputs[~active] = 0.0
        self.controller_states[~active] = 0.0
        self.inputs = inputs
        h = self.sample_time
        k1 = unicycle_derivative(self.states, inputs, self.constants)
        k2 = unicycle_derivative(self.states + 0.5 * h * k1, inputs, self.constants)
        k3 = unicycle_derivative(self.states + 0.5 * h * k2, inputs, self.constants)
        k4 = unicycle_derivative(self.states + h * k3, inputs, self.constants)
        self.states = self.states + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        self.states[~active, 3:] = 0.0
