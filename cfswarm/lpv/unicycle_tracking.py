"""N dynamic unicycles (3.1) tracking handle-point references with the gain-scheduled LPV controller (Figure 3.5)."""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.gridded_controller import GriddedController
from cfswarm.lpv.parameters import UnicycleConstants
from cfswarm.lpv.unicycle_model import handle_point, handle_point_velocity, rotation_to_body, unicycle_derivative


class UnicycleTrackingLoop:
    """The physical layer of one unicycle swarm: plant states (N, 5), controller states (N, n_K).

    Each step the handle-point error is turned into the body frame, e~ = R_psi (r - q_d) (the
    orthonormal blocks of Figure 3.3), the controller scheduled on rho gives [f, tau_psi], plus the
    feed-forward of the reference's velocity and acceleration when they are given, and the
    nonlinear unicycle (3.1) is integrated by RK4 with the input held. The controller runs
    discretised exactly (zero-order hold) at the step `sample_time`. Each step updates the four
    arrays in place, so a compiled twin of it (sim.unicycle_kernel) may hold them for good.

    rho follows the unicycle's v_t = d omega (3.10) through SchedulingRange.admissible_step, so it
    stays in the range and under the rate bound the controller was synthesised for. Scheduled on
    v_t itself, the controller fed v_t back through its parameter-dependent matrices times its own
    states, which are not zero while it follows a moving reference: a loop no frozen design sees,
    its gain growing with the speed, that oscillated at about 7 rad/s from about 0.7 m/s on. The
    filter's time constant, the range over the rate bound, puts that loop's corner far below it.
    The feed-forward takes the flocking filter's corrections (2-3 rad/s) off the feedback loop,
    which lags them by tens of degrees and then weaves with the filter.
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
        self.scheduling_range = controller.scheduling
        self.schedule = np.clip(self.tangential_velocities(), controller.scheduling.low, controller.scheduling.high)  # (N,) rho

    @staticmethod
    def states_with_handle_at(handle_xy: np.ndarray, headings: np.ndarray, constants: UnicycleConstants) -> np.ndarray:
        """(N, 5) unicycles at rest with heading psi (N,) whose handle points lie at handle_xy (N, 2)."""
        d = constants.handle_distance_m
        centre = handle_xy - d * np.column_stack([np.cos(headings), np.sin(headings)])
        return np.column_stack([centre, headings, np.zeros((headings.size, 2))])

    def tangential_velocities(self) -> np.ndarray:
        """(N,) v_t = d omega (m/s), the handle point's tangential velocity and the parameter of (3.10)."""
        return self.constants.handle_distance_m * self.states[:, 4]

    def handle_positions(self) -> np.ndarray:
        """(N, 2) world positions of the handle points."""
        return handle_point(self.states, self.constants)

    def handle_velocities(self) -> np.ndarray:
        """(N, 2) world velocities of the handle points."""
        return handle_point_velocity(self.states, self.constants)

    def feedforward(self, velocities: np.ndarray, accelerations: np.ndarray) -> np.ndarray:
        """(N, 2) [f, tau_psi] that keep [v_n, v_t] = R_psi p_ref along a reference with velocity and acceleration (N, 2), from (3.3).

        d/dt (R_psi p) = R_psi a + omega [p~_t, -p~_n] with p~ = R_psi p, and v_n' = f/m, v_t' = d tau/I_z.
        """
        rotation = rotation_to_body(self.states[:, 2])
        body_velocity = np.einsum("kij,kj->ki", rotation, velocities)
        omega = self.states[:, 4]
        body_rate = np.einsum("kij,kj->ki", rotation, accelerations)
        body_rate[:, 0] += omega * body_velocity[:, 1]
        body_rate[:, 1] -= omega * body_velocity[:, 0]
        c = self.constants
        return body_rate * np.array([c.mass_kg, c.yaw_inertia_kg_m2 / c.handle_distance_m])

    def step(
        self,
        references: np.ndarray,
        active: np.ndarray,
        velocities: np.ndarray | None = None,
        accelerations: np.ndarray | None = None,
    ) -> None:
        """Advance every unicycle one sample towards references (N, 2), moving with velocities and accelerations (N, 2) if given.

        The LPV controller acts on the body-frame error; the reference's own motion, when given,
        enters as the feed-forward of `feedforward`. Inactive unicycles (N,) brake to rest and reset.
        """
        errors = np.einsum("kij,kj->ki", rotation_to_body(self.states[:, 2]), references - self.handle_positions())
        inputs, self.controller_states[:] = self.sampled.step(self.controller_states, errors, self.schedule)
        if velocities is not None:
            inputs += self.feedforward(velocities, np.zeros_like(velocities) if accelerations is None else accelerations)
        inputs[~active] = 0.0
        self.controller_states[~active] = 0.0
        self.inputs[:] = inputs
        h = self.sample_time
        k1 = unicycle_derivative(self.states, inputs, self.constants)
        k2 = unicycle_derivative(self.states + 0.5 * h * k1, inputs, self.constants)
        k3 = unicycle_derivative(self.states + 0.5 * h * k2, inputs, self.constants)
        k4 = unicycle_derivative(self.states + h * k3, inputs, self.constants)
        self.states += (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        self.states[~active, 3:] = 0.0
        self.schedule[:] = self.scheduling_range.admissible_step(self.schedule, self.tangential_velocities(), h)
        self.schedule[~active] = 0.0
