"""The Hippocampus AUV: nonlinear model (3.13) in NED coordinates and its quasi-LPV position and attitude subsystems (3.14)-(3.15)."""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.auv_parameters import AuvConstants
from cfswarm.lpv.state_space import StateSpace

# State of (3.13), per agent: eta = [q_x, q_y, q_z, phi, theta, psi] (NED, rad), nu = [u, v, w, p, q, r]
# (body frame, m/s and rad/s); inputs tau = [f, tau_phi, tau_theta, tau_psi] (N, N m).
N_STATES = 12
N_INPUTS = 4
POSITION, ATTITUDE, LINEAR, ANGULAR = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)
# The project's world frame (x, y, z up) is the NED frame turned half a turn about x: (x, -y, -z).
WORLD_FROM_NED = np.array([1.0, -1.0, -1.0])


def rotation(attitude: np.ndarray) -> np.ndarray:
    """(N, 3, 3) R_{phi theta psi} of (3.13), body -> NED, for attitudes (N, 3) [phi, theta, psi]."""
    cf, sf = np.cos(attitude[:, 0]), np.sin(attitude[:, 0])
    ct, st = np.cos(attitude[:, 1]), np.sin(attitude[:, 1])
    cp, sp = np.cos(attitude[:, 2]), np.sin(attitude[:, 2])
    matrix = np.empty((attitude.shape[0], 3, 3))
    matrix[:, 0, 0], matrix[:, 0, 1], matrix[:, 0, 2] = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    matrix[:, 1, 0], matrix[:, 1, 1], matrix[:, 1, 2] = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    matrix[:, 2, 0], matrix[:, 2, 1], matrix[:, 2, 2] = -st, ct * sf, ct * cf
    return matrix


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 3) row-wise a x b of (N, 3) arrays (numpy's cross costs more than the model's arithmetic at few agents)."""
    return np.column_stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]])


def rate_transform(attitude: np.ndarray) -> np.ndarray:
    """(N, 3, 3) T_{phi theta psi} of (3.13): Euler-angle rates from body rates, for attitudes (N, 3)."""
    cf, sf = np.cos(attitude[:, 0]), np.sin(attitude[:, 0])
    ct, tt = np.cos(attitude[:, 1]), np.tan(attitude[:, 1])
    matrix = np.zeros((attitude.shape[0], 3, 3))
    matrix[:, 0, 0], matrix[:, 0, 1], matrix[:, 0, 2] = 1.0, sf * tt, cf * tt
    matrix[:, 1, 1], matrix[:, 1, 2] = cf, -sf
    matrix[:, 2, 1], matrix[:, 2, 2] = sf / ct, cf / ct
    return matrix


def auv_derivative(state: np.ndarray, inputs: np.ndarray, constants: AuvConstants) -> np.ndarray:
    """Time derivative of the nonlinear AUV (3.13) for N agents at once: state (N, 12), inputs (N, 4) -> (N, 12).

    M nu' = tau - C(nu) nu - D(nu) nu - G(eta) with M = M_RB + M_A diagonal. The thesis names C(nu)
    but does not write it: here it is Fossen's rigid-body plus added-mass Coriolis of a diagonal M
    about the centre of gravity (Kirchhoff's equations), which with Table 3.1's symmetric hull
    leaves the Munk moments (m_x - m_z) u w, (m_y - m_x) u v and the sway/heave couplings to rates.
    """
    attitude, linear, angular = state[:, ATTITUDE], state[:, LINEAR], state[:, ANGULAR]
    mass = constants.translational_mass
    inertia = constants.rotational_inertia
    momentum = linear * mass  # (N, 3)
    spin = angular * inertia  # (N, 3)
    force = -cross(angular, momentum) + constants.damping_kg_per_m * np.abs(linear) * linear
    force[:, 0] += inputs[:, 0]
    moment = -cross(angular, spin) - cross(linear, momentum)
    moment += constants.angular_damping_kg_m2 * np.abs(angular) * angular + inputs[:, 1:]
    restoring = constants.restoring_moment
    moment[:, 0] -= restoring * np.cos(attitude[:, 1]) * np.sin(attitude[:, 0])
    moment[:, 1] -= restoring * np.sin(attitude[:, 1])
    derivative = np.empty_like(state)
    derivative[:, POSITION] = (rotation(attitude) @ linear[:, :, None])[:, :, 0]
    derivative[:, ATTITUDE] = (rate_transform(attitude) @ angular[:, :, None])[:, :, 0]
    derivative[:, LINEAR] = force / mass
    derivative[:, ANGULAR] = moment / inertia
    return derivative


def attitude_lpv(rho: np.ndarray, constants: AuvConstants) -> StateSpace:
    """The frozen attitude subsystem G_in (3.15) at rho_in = [theta, |omega_x|, |omega_y|, |omega_z|].

    State [phi, theta, psi, omega_x, omega_y, omega_z], inputs [tau_phi, tau_theta, tau_psi],
    outputs [phi, theta, psi]. As printed, (3.15) has slips that this model corrects: the yaw row
    is 1 + theta^2/2 (the series of 1/cos theta; 1 - theta^2/2 is cos theta), the buoyancy terms
    restore (sign -) and are divided by the inertia like the rest of the row, and the pitch term
    is z_g m g (1 - theta^2/6) theta (the series of sin theta, not sin theta times theta).
    """
    theta = float(rho[0])
    rates = np.asarray(rho[1:], dtype=float)
    inertia = constants.rotational_inertia
    restoring = constants.restoring_moment
    A = np.zeros((6, 6))
    A[0, 3] = 1.0
    A[0, 5] = theta + theta**3 / 3.0
    A[1, 4] = 1.0
    A[2, 5] = 1.0 + theta**2 / 2.0
    A[3, 0] = -restoring * (1.0 - theta**2 / 2.0) / inertia[0]
    A[4, 1] = -restoring * (1.0 - theta**2 / 6.0) / inertia[1]
    A[3:, 3:] = np.diag(constants.angular_damping_kg_m2 * rates / inertia)
    B = np.vstack([np.zeros((3, 3)), np.diag(1.0 / inertia)])
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    return StateSpace(A, B, C, np.zeros((3, 3)))


def position_lpv(rho: np.ndarray, constants: AuvConstants) -> StateSpace:
    """The frozen position subsystem G_out (3.14) at rho_out = [theta, psi, u, v, w].

    State [q_x, q_y, q_z, u, v, w], inputs [f, theta, psi], outputs [q_x, q_y, q_z]. The second-order
    Taylor series of R_{phi theta psi} (phi = 0) with each state-parameter product split evenly
    between the state and the input, as section 3.2.1 derives it. Two slips of the printed matrix
    are corrected: -w theta/4 (from -theta^2 w/2) belongs to the theta column of the q_z row, and
    the damping rows are -|X_|v|| |u|/(m - X_vdot) (damping, where the printed sign would drive).
    """
    theta, psi, u, v, w = (float(value) for value in rho)
    mass = constants.translational_mass
    A = np.zeros((6, 6))
    A[0, 3:] = [
        1.0 - psi**2 / 4.0 - theta**2 / 4.0 + theta**2 * psi**2 / 4.0,
        -psi / 2.0 + psi**3 / 6.0,
        theta / 2.0 - theta * psi**2 / 2.0 - theta**3 / 6.0 + theta**3 * psi**2 / 12.0,
    ]
    A[1, 3:] = [
        psi / 2.0 - psi * theta**2 / 2.0 - psi**3 / 6.0 + theta**2 * psi**3 / 12.0,
        1.0 - psi**2 / 4.0,
        psi * theta / 3.0 - psi * theta**3 / 6.0 - theta * psi**3 / 6.0 + theta**3 * psi**3 / 36.0,
    ]
    A[2, 3:] = [-theta / 2.0 + theta**3 / 6.0, 0.0, 1.0 - theta**2 / 4.0]
    A[3:, 3:] = np.diag(constants.damping_kg_per_m * np.abs([u, v, w]) / mass)
    B = np.zeros((6, 3))
    B[0, 1:] = [-u * theta / 4.0 + w / 2.0, -u * psi / 4.0 - v / 2.0]
    B[1, 1:] = [w * psi / 3.0, u / 2.0 - v * psi / 4.0 + w * theta / 3.0]
    B[2, 1:] = [-u / 2.0 - w * theta / 4.0, 0.0]
    B[3, 0] = 1.0 / mass[0]
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    return StateSpace(A, B, C, np.zeros((3, 3)))
