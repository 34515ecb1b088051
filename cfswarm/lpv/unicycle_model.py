"""The dynamic unicycle as a quasi-LPV system: handle-point model (3.10), its Euler discretisation (3.11), and the 3-D unicycle (B.5)."""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.parameters import UnicycleConstants
from cfswarm.lpv.state_space import StateSpace

# State of (3.10): [q~x_d, q~y_d, v_n, v_t] in the rotated frame; inputs [f (N), tau_psi (N m)];
# outputs [q~x_d, q~y_d].
N_STATES = 4
N_INPUTS = 2
N_OUTPUTS = 2


def handle_point_lpv(rho: float, constants: UnicycleConstants) -> StateSpace:
    """The frozen quasi-LPV handle-point model (3.10) at rho = v_t (m/s)."""
    d = constants.handle_distance_m
    A = np.array(
        [
            [0.0, rho / d, 1.0, 0.0],
            [-rho / d, 0.0, 0.0, 1.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        ]
    )
    B = np.array([[0.0, 0.0], [0.0, 0.0], [1.0 / constants.mass_kg, 0.0], [0.0, d / constants.yaw_inertia_kg_m2]])
    C = np.hstack([np.eye(2), np.zeros((2, 2))])
    return StateSpace(A, B, C, np.zeros((2, 2)))


def handle_point_lpv_discrete(theta: float, constants: UnicycleConstants, sample_time: float) -> StateSpace:
    """The Euler-discretised quasi-LPV model (3.11) at theta(k) = v_t(k), sample time T_s (s)."""
    frozen = handle_point_lpv(theta, constants)
    return StateSpace(
        A=np.eye(N_STATES) + sample_time * frozen.A,
        B=sample_time * frozen.B,
        C=frozen.C,
        D=frozen.D,
        sample_time=sample_time,
    )


def handle_point_lpv_3d(v_y: float, v_z: float, pitch: float, constants: UnicycleConstants) -> StateSpace:
    """The 3-D unicycle's quasi-LPV model (B.5) at rho = [v_y~, v_z~, theta].

    State [x~_d, y~_d, z~_d, v_x~, v_y~, v_z~]; inputs [f/m, tau_psi/I_z, tau_theta/I_y] as in (B.5);
    outputs the handle-point position [x~_d, y~_d, z~_d].
    """
    d = constants.handle_distance_m
    A = np.zeros((6, 6))
    A[0, 1] = v_y / d * np.cos(pitch)
    A[0, 2] = v_z / d
    A[0, 3] = 1.0
    A[1, 0] = -v_y / d
    A[1, 4] = np.cos(pitch)
    A[2, 5] = 1.0
    B = np.zeros((6, 3))
    B[3, 0] = 1.0
    B[4, 1] = d
    B[5, 2] = d
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    return StateSpace(A, B, C, np.zeros((3, 3)))


def unicycle_derivative(state: np.ndarray, inputs: np.ndarray, constants: UnicycleConstants) -> np.ndarray:
    """Time derivative of the nonlinear dynamic unicycle (3.1) for N agents at once.

    state: (N, 5) [q_x, q_y, psi, v_n, omega]; inputs: (N, 2) [f (N), tau_psi (N m)]; returns (N, 5).
    """
    psi, v_n = state[:, 2], state[:, 3]
    derivative = np.empty_like(state)
    derivative[:, 0] = v_n * np.cos(psi)
    derivative[:, 1] = v_n * np.sin(psi)
    derivative[:, 2] = state[:, 4]
    derivative[:, 3] = inputs[:, 0] / constants.mass_kg
    derivative[:, 4] = inputs[:, 1] / constants.yaw_inertia_kg_m2
    return derivative


def handle_point(state: np.ndarray, constants: UnicycleConstants) -> np.ndarray:
    """(N, 2) world position of the handle point (3.2) of unicycles in state (N, 5)."""
    d = constants.handle_distance_m
    psi = state[:, 2]
    return state[:, :2] + d * np.stack([np.cos(psi), np.sin(psi)], axis=1)


def handle_point_velocity(state: np.ndarray, constants: UnicycleConstants) -> np.ndarray:
    """(N, 2) world velocity of the handle point, from (3.3): v_n [cos, sin] + v_t [-sin, cos]."""
    psi, v_n = state[:, 2], state[:, 3]
    v_t = constants.handle_distance_m * state[:, 4]
    cos, sin = np.cos(psi), np.sin(psi)
    return np.stack([v_n * cos - v_t * sin, v_n * sin + v_t * cos], axis=1)


def rotation_to_body(psi: np.ndarray) -> np.ndarray:
    """(N, 2, 2) the orthonormal CCW transformation R_psi of (3.4), world -> rotated frame; psi: (N,)."""
    cos, sin = np.cos(psi), np.sin(psi)
    return np.stack([np.stack([cos, sin], axis=-1), np.stack([-sin, cos], axis=-1)], axis=-2)
