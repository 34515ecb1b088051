"""Algorithm 1 on a modal subsystem: one DT polytopic LPV controller K(rho) for every Laplacian eigenvalue lambda at once.

The modal plants (4.16)/(4.19) depend on rho (scheduled, measured) and on lambda (a constant the
agent does not know), so the controller must be the same at lambda_2 and lambda_N (Corollary 4.1).
lambda enters the measurement matrix, which breaks the linearising change of variables of
Algorithm 1; with the slack block J held fixed it is linear again (see `synthesize_modal`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport, positive_definite, solve
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant

ADVICE = "no controller meets these weights at every vertex; relax the weights or narrow the parameter ranges"


@dataclass(frozen=True)
class VertexControllers:
    """The controller at each rho vertex, the same for every lambda: A (V, n, n), B (V, n, n_e), C (V, n_u, n), D (V, n_u, n_e).

    gamma is the certified l2 gain of the modal closed loop over all vertices; gamma_scheduled the
    lower bound of a controller also scheduled on lambda (step 1), equal to gamma for one lambda.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    gamma: float
    gamma_scheduled: float
    reports: tuple[SolveReport, ...]


def _check_structure(plants: Sequence[Sequence[GeneralizedPlant]]) -> None:
    """B_u and D_zu the same at every vertex, C_e the same across rho (Assumption 2 of Algorithm 1)."""
    first = plants[0][0]
    for row in plants:
        for plant in row:
            for name in ("B2", "D12"):
                if not np.array_equal(getattr(plant, name), getattr(first, name)):
                    raise ValueError(f"Algorithm 1 needs {name} to be the same at every vertex (Assumption 2)")
    for a in range(len(plants[0])):
        for row in plants[1:]:
            if not np.array_equal(row[a].C2, plants[0][a].C2) or not np.array_equal(row[a].D21, plants[0][a].D21):
                raise ValueError("Algorithm 1 needs C_e and D_er to be the same at every rho vertex (Assumption 2)")


def _dilated_lmi(plant: GeneralizedPlant, J, N, S, U, V, W, X, P_now, P_next, gamma) -> cp.Expression:
    """The dilated l2-performance LMI of Algorithm 1 at one vertex, after the congruence T = [I Z11; 0 Z21]."""
    n = plant.n_states
    A, B, C = plant.A, plant.B2, plant.C2
    B_r, C_z, D_zr, D_zu, D_er = plant.B1, plant.C1, plant.D11, plant.D12, plant.D21
    n_r, n_z = B_r.shape[1], C_z.shape[0]
    eye = np.eye(n)
    dilation = cp.bmat([[J + J.T, eye + S.T], [S + eye, N + N.T]])
    transition = cp.bmat([[A @ J + B @ W, A + B @ X @ C], [U, N @ A + V @ C]])
    disturbance = cp.vstack([B_r + B @ X @ D_er, N @ B_r + V @ D_er])
    output = cp.vstack([(C_z @ J + D_zu @ W).T, (C_z + D_zu @ X @ C).T])
    feedthrough = D_zr + D_zu @ X @ D_er
    return cp.bmat(
        [
            [P_next, transition, disturbance, np.zeros((2 * n, n_z))],
            [transition.T, dilation - P_now, np.zeros((2 * n, n_r)), output],
            [disturbance.T, np.zeros((n_r, 2 * n)), gamma * np.eye(n_r), feedthrough.T],
            [np.zeros((n_z, 2 * n)), output.T, feedthrough, gamma * np.eye(n_z)],
        ]
    )


def _solve_vertices(plants, fixed_J: np.ndarray | None, solver: str, name: str):
    """One LMI problem over all vertices (i, a) and all pairs (i now, j next) of the same lambda a.

    fixed_J None: every vertex has its own controller variables (a controller scheduled on lambda
    too). fixed_J given: the controller variables are shared across lambda, U and W shifted by the
    lambda-dependent terms N A1 J + V C1 J and X C1 J that the recovery would otherwise leave in A_K
    and C_K, which is linear because J is a constant.
    """
    n_rho, n_lambda = len(plants), len(plants[0])
    first = plants[0][0]
    n, n_u, n_e = first.n_states, first.n_controls, first.n_measurements
    J = cp.Variable((n, n)) if fixed_J is None else fixed_J
    N, S = cp.Variable((n, n)), cp.Variable((n, n))
    gamma = cp.Variable(nonneg=True)
    shared = fixed_J is not None
    per_lambda = 1 if shared else n_lambda
    U = [[cp.Variable((n, n)) for _ in range(per_lambda)] for _ in range(n_rho)]
    V = [[cp.Variable((n, n_e)) for _ in range(per_lambda)] for _ in range(n_rho)]
    W = [[cp.Variable((n_u, n)) for _ in range(per_lambda)] for _ in range(n_rho)]
    X = [[cp.Variable((n_u, n_e)) for _ in range(per_lambda)] for _ in range(n_rho)]
    P = [[cp.Variable((2 * n, 2 * n), symmetric=True) for _ in range(n_lambda)] for _ in range(n_rho)]
    constraints = [positive_definite(p) for row in P for p in row]
    for a in range(n_lambda):
        for i in range(n_rho):
            plant = plants[i][a]
            if shared:
                A1, C1 = plant.A - plants[i][0].A, plant.C2 - plants[i][0].C2
                U_ia = U[i][0] + N @ A1 @ J + V[i][0] @ C1 @ J
                W_ia = W[i][0] + X[i][0] @ C1 @ J
                V_ia, X_ia = V[i][0], X[i][0]
            else:
                U_ia, V_ia, W_ia, X_ia = U[i][a], V[i][a], W[i][a], X[i][a]
            for j in range(n_rho):
                lmi = _dilated_lmi(plant, J, N, S, U_ia, V_ia, W_ia, X_ia, P[i][a], P[j][a], gamma)
                constraints.append(positive_definite(lmi))
    report = solve(cp.Problem(cp.Minimize(gamma), constraints), name, solver, advice=ADVICE)
    J_value = J.value if fixed_J is None else fixed_J
    values = [[(U[i][0].value, V[i][0].value, W[i][0].value, X[i][0].value)] for i in range(n_rho)]
    return float(gamma.value), J_value, N.value, S.value, values, report


def _recover(plant: GeneralizedPlant, J, N, S, U, V, W, X) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 1, step 2: the vertex controller from the LMI variables with L = I and R = S - N J."""
    A, B, C = plant.A, plant.B2, plant.C2
    R = S - N @ J
    D_K = X
    C_K = W - D_K @ C @ J
    B_K = np.linalg.solve(R, V - N @ B @ D_K)
    A_K = np.linalg.solve(R, U - N @ A @ J - R @ B_K @ C @ J - N @ B @ W)
    return A_K, B_K, C_K, D_K


def synthesize_modal(
    plants: Sequence[Sequence[GeneralizedPlant]], solver: str = DEFAULT_SOLVER, name: str = "modal LPV synthesis"
) -> VertexControllers:
    """Minimise the l2 gain of the modal closed loop over all (rho vertex i, lambda a) at once; plants[i][a].

    Step 1 lets the controller depend on lambda as well (convex, a lower bound); step 2 keeps that
    slack block J and finds the one controller per rho vertex valid for every lambda. With one
    lambda step 1 is Algorithm 1 itself and step 2 is skipped.
    """
    _check_structure(plants)
    gamma_1, J, N, S, values, report_1 = _solve_vertices(plants, None, solver, f"{name}, step 1")
    reports = (report_1,)
    gamma = gamma_1
    if len(plants[0]) > 1:
        gamma, J, N, S, values, report_2 = _solve_vertices(plants, J, solver, f"{name}, step 2 (one controller for all lambda)")
        reports += (report_2,)
    matrices = [_recover(plants[i][0], J, N, S, *values[i][0]) for i in range(len(plants))]
    A, B, C, D = (np.array([m[k] for m in matrices]) for k in range(4))
    return VertexControllers(A, B, C, D, gamma=gamma, gamma_scheduled=gamma_1, reports=reports)
