"""Discrete-time polytopic LPV output-feedback synthesis with dilated LMIs (Algorithm 1)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from cfswarm.lpv.gridded_controller import PolytopicController
from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport, positive_definite, solve
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant
from cfswarm.lpv.scheduling import SchedulingRange


@dataclass(frozen=True)
class PolytopicSynthesis:
    """The least gamma found by Algorithm 1, the vertex controllers, and the solver's report."""

    gamma: float
    controller: PolytopicController
    report: SolveReport


def _check_assumptions(plants: Sequence[GeneralizedPlant]) -> None:
    """Assumption 2 of Algorithm 1: B_u, C_e, D_zu, D_er (and here B_r, C_z, D_zr) are the same at every vertex."""
    first = plants[0]
    for plant in plants[1:]:
        for name in ("B1", "B2", "C1", "C2", "D11", "D12", "D21"):
            if not np.array_equal(getattr(plant, name), getattr(first, name)):
                raise ValueError(
                    f"Algorithm 1 needs {name} to be the same at every vertex (Assumption 2); "
                    "move the parameter dependence into A with a pre- or post-filter"
                )


def synthesize_polytopic(
    plants: Sequence[GeneralizedPlant],
    scheduling: SchedulingRange,
    solver: str = DEFAULT_SOLVER,
) -> PolytopicSynthesis:
    """Minimise the l2 gain of the polytopic closed loop over vertex controllers K_i (Algorithm 1, steps 1-3).

    Dilated LMIs: a common slack G, written through J, N, S after the congruence T = [I Z11; 0 Z21]
    (Z = G^-1), and vertex Lyapunov matrices P_i; the LMI is imposed for every pair (vertex now,
    vertex next), which allows arbitrarily fast parameter variation, with gain gamma as in (2.21).
    """
    _check_assumptions(plants)
    first = plants[0]
    n, n_u, n_e = first.n_states, first.n_controls, first.n_measurements
    n_r, n_z = first.B1.shape[1], first.C1.shape[0]
    B, C = first.B2, first.C2
    B_r, C_z, D_zr, D_zu, D_er = first.B1, first.C1, first.D11, first.D12, first.D21
    eye = np.eye(n)
    J = cp.Variable((n, n))
    N = cp.Variable((n, n))
    S = cp.Variable((n, n))
    gamma = cp.Variable(nonneg=True)
    P = [cp.Variable((2 * n, 2 * n), symmetric=True) for _ in plants]
    U = [cp.Variable((n, n)) for _ in plants]
    V = [cp.Variable((n, n_e)) for _ in plants]
    W = [cp.Variable((n_u, n)) for _ in plants]
    X = [cp.Variable((n_u, n_e)) for _ in plants]
    dilation = cp.bmat([[J + J.T, eye + S.T], [S + eye, N + N.T]])
    constraints = [positive_definite(p) for p in P]
    for i, plant in enumerate(plants):
        A = plant.A
        transition = cp.bmat([[A @ J + B @ W[i], A + B @ X[i] @ C], [U[i], N @ A + V[i] @ C]])
        disturbance = cp.vstack([B_r + B @ X[i] @ D_er, N @ B_r + V[i] @ D_er])
        output = cp.vstack([(C_z @ J + D_zu @ W[i]).T, (C_z + D_zu @ X[i] @ C).T])
        feedthrough = D_zr + D_zu @ X[i] @ D_er
        for j in range(len(plants)):
            block = cp.bmat(
                [
                    [P[j], transition, disturbance, np.zeros((2 * n, n_z))],
                    [transition.T, dilation - P[i], np.zeros((2 * n, n_r)), output],
                    [disturbance.T, np.zeros((n_r, 2 * n)), gamma * np.eye(n_r), feedthrough.T],
                    [np.zeros((n_z, 2 * n)), output.T, feedthrough, gamma * np.eye(n_z)],
                ]
            )
            constraints.append(positive_definite(block))
    report = solve(
        cp.Problem(cp.Minimize(gamma), constraints),
        "polytopic LPV synthesis (Algorithm 1)",
        solver,
        advice="no polytopic controller meets these weights; relax W_t or W_ut or narrow the parameter range",
    )
    # Step 2: recover the vertex controllers with L = I and R = S - N J (so S = N J + R L).
    J_v, N_v, S_v = J.value, N.value, S.value
    R_inv = np.linalg.inv(S_v - N_v @ J_v)
    A_list, B_list, C_list, D_list = [], [], [], []
    for i, plant in enumerate(plants):
        D_K = X[i].value
        C_K = W[i].value - D_K @ C @ J_v
        B_K = R_inv @ (V[i].value - N_v @ B @ D_K)
        A_K = R_inv @ (U[i].value - N_v @ plant.A @ J_v - (S_v - N_v @ J_v) @ B_K @ C @ J_v - N_v @ B @ W[i].value)
        A_list.append(A_K)
        B_list.append(B_K)
        C_list.append(C_K)
        D_list.append(D_K)
    controller = PolytopicController(
        A=np.array(A_list),
        B=np.array(B_list),
        C=np.array(C_list),
        D=np.array(D_list),
        scheduling=scheduling,
        sample_time=float(first.sample_time),
        gamma=float(gamma.value),
    )
    return PolytopicSynthesis(float(gamma.value), controller, report)
