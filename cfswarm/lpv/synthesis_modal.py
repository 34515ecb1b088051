"""Algorithm 1 for vertex plants whose every matrix but B_u, D_zu, C_e and D_er may change between vertices.

The modal subsystem (4.19) and the filter loop of Figure 4.3 carry their parameter in the
performance channels too, which synthesis_dt's set-up (one B_r, C_z, D_zr for all vertices)
does not allow; the LMIs stay linear in the plant data either way.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport, positive_definite, solve
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant

ADVICE = "no controller meets these weights at every vertex; relax the weights or narrow the parameter range"


@dataclass(frozen=True)
class VertexControllers:
    """The controller at each vertex, A (V, n, n), B (V, n, n_e), C (V, n_u, n), D (V, n_u, n_e), and its certified l2 gain."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    gamma: float
    report: SolveReport


def _check_structure(plants: Sequence[GeneralizedPlant]) -> None:
    """Assumption 2 of Algorithm 1: B_u, D_zu, C_e and D_er the same at every vertex."""
    first = plants[0]
    for plant in plants[1:]:
        for name in ("B2", "D12", "C2", "D21"):
            if not np.array_equal(getattr(plant, name), getattr(first, name)):
                raise ValueError(f"Algorithm 1 needs {name} to be the same at every vertex (Assumption 2)")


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


def _recover(plant: GeneralizedPlant, J, N, S, U, V, W, X) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 1, step 2: the vertex controller from the LMI variables with L = I and R = S - N J."""
    A, B, C = plant.A, plant.B2, plant.C2
    R = S - N @ J
    D_K = X
    C_K = W - D_K @ C @ J
    B_K = np.linalg.solve(R, V - N @ B @ D_K)
    A_K = np.linalg.solve(R, U - N @ A @ J - R @ B_K @ C @ J - N @ B @ W)
    return A_K, B_K, C_K, D_K


def synthesize_vertices(
    plants: Sequence[GeneralizedPlant], solver: str = DEFAULT_SOLVER, name: str = "polytopic LPV synthesis"
) -> VertexControllers:
    """Minimise the l2 gain of the polytopic closed loop over vertex controllers (Algorithm 1, steps 1-2).

    A common slack (J, N, S), a Lyapunov matrix per vertex, and the LMI for every pair (vertex now,
    vertex next): arbitrarily fast variation of the parameter.
    """
    _check_structure(plants)
    first = plants[0]
    n, n_u, n_e = first.n_states, first.n_controls, first.n_measurements
    J, N, S = (cp.Variable((n, n)) for _ in range(3))
    gamma = cp.Variable(nonneg=True)
    U = [cp.Variable((n, n)) for _ in plants]
    V = [cp.Variable((n, n_e)) for _ in plants]
    W = [cp.Variable((n_u, n)) for _ in plants]
    X = [cp.Variable((n_u, n_e)) for _ in plants]
    P = [cp.Variable((2 * n, 2 * n), symmetric=True) for _ in plants]
    constraints = [positive_definite(p) for p in P]
    for i, plant in enumerate(plants):
        for j in range(len(plants)):
            constraints.append(positive_definite(_dilated_lmi(plant, J, N, S, U[i], V[i], W[i], X[i], P[i], P[j], gamma)))
    report = solve(cp.Problem(cp.Minimize(gamma), constraints), name, solver, advice=ADVICE)
    matrices = [
        _recover(plant, J.value, N.value, S.value, U[i].value, V[i].value, W[i].value, X[i].value)
        for i, plant in enumerate(plants)
    ]
    A, B, C, D = (np.array([m[k] for m in matrices]) for k in range(4))
    return VertexControllers(A, B, C, D, gamma=float(gamma.value), report=report)
