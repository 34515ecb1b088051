"""Least-squares field gradient and Hessian from neighbours' measurements (Algorithms 2 and 3, (5.29)-(5.35)).

Each agent i fits the Taylor model Psi_j - Psi_i = d_ij' g_i + d_ij' H_i d_ij / 2 (5.29) to its
neighbours j. The normal equations (5.31) are accumulated over the pair list (memory O(pairs),
not O(N^2)), equilibrated, and solved per agent through a batched eigen-decomposition, which is
also the rank and conditioning check. Agents whose neighbourhood is too small or degenerate get
the thesis's fallback: gradient 0 (Algorithm 3 step 2), Hessian replaced by the identity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.graph import scatter_sum

MAX_CONDITION = 1e4  # of the equilibrated normal matrix, i.e. 100 on the data matrix Phi_i: beyond it
# (a nearly collinear neighbourhood) measurement noise is amplified more than a hundredfold and
# the thesis's fallback is the safer answer


@dataclass(frozen=True)
class FieldEstimate:
    """gradient (N, m), hessian (N, m, m); *_ok (N,) say where the estimate (not a fallback) is used."""

    gradient: np.ndarray
    hessian: np.ndarray
    gradient_ok: np.ndarray
    hessian_ok: np.ndarray


def minimum_neighbours(dimension: int, hessian: bool) -> int:
    """Neighbours an agent needs: m for the gradient (Alg. 3), 5 in 2-D / 9 in 3-D with the Hessian (Alg. 2)."""
    if hessian:
        return 5 if dimension == 2 else 9
    return dimension


def _quadratic_features(d: np.ndarray) -> np.ndarray:
    """Rows of Phi_i (5.30) for differences d (P, m): [d, d_k d_l (k <= l), halved on the diagonal]."""
    m = d.shape[1]
    columns = [d[:, k] for k in range(m)]
    for k in range(m):
        for l in range(k, m):
            columns.append(d[:, k] * d[:, l] * (0.5 if k == l else 1.0))
    return np.stack(columns, axis=1)


def _hessian_from_parameters(theta: np.ndarray, m: int) -> np.ndarray:
    """Unpack the quadratic part of Theta_i (N, p) into symmetric Hessians (N, m, m)."""
    hess = np.zeros((theta.shape[0], m, m))
    col = m
    for k in range(m):
        for l in range(k, m):
            hess[:, k, l] = theta[:, col]
            hess[:, l, k] = theta[:, col]
            col += 1
    return hess


def _solve_normal_equations(
    n: int, owner: np.ndarray, features: np.ndarray, delta: np.ndarray, needed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Solve sum_j phi phi' theta = sum_j phi delta per agent; returns theta (N, p) and ok (N,)."""
    normal = scatter_sum(owner, features[:, :, None] * features[:, None, :], n)
    rhs = scatter_sum(owner, features * delta[:, None], n)
    counts = np.bincount(owner, minlength=n)
    diag = np.einsum("nii->ni", normal)
    scale = 1.0 / np.sqrt(np.where(diag > 0.0, diag, 1.0))
    equilibrated = normal * scale[:, :, None] * scale[:, None, :]
    eigenvalues, eigenvectors = np.linalg.eigh(equilibrated)
    top = eigenvalues[:, -1:]
    ok = (counts >= needed) & np.all(diag > 0.0, axis=1) & (eigenvalues[:, 0] > top[:, 0] / MAX_CONDITION)
    safe = np.where(ok[:, None], eigenvalues, 1.0)
    projected = np.einsum("npk,np->nk", eigenvectors, rhs * scale) / safe
    theta = np.einsum("npk,nk->np", eigenvectors, projected) * scale
    theta[~ok] = 0.0
    return theta, ok


def estimate_field(positions: np.ndarray, psi: np.ndarray, pairs: np.ndarray, hessian: bool) -> FieldEstimate:
    """Gradient (and Hessian when asked) at every agent from its neighbours (positions (N, m), psi (N,)).

    pairs (P, 2) are the communication links; both directions are used. With `hessian` the
    full quadratic model of Algorithm 2 is fitted where the neighbourhood allows, and the
    gradient-only fit of Algorithm 3 (Hessian = identity) elsewhere.
    """
    n, m = positions.shape
    owner = np.concatenate([pairs[:, 0], pairs[:, 1]])
    other = np.concatenate([pairs[:, 1], pairs[:, 0]])
    d = positions[other] - positions[owner]
    delta = psi[other] - psi[owner]
    grad_theta, grad_ok = _solve_normal_equations(n, owner, d, delta, minimum_neighbours(m, False))
    gradient = grad_theta
    hess = np.broadcast_to(np.eye(m), (n, m, m)).copy()
    hess_ok = np.zeros(n, dtype=bool)
    if hessian:
        theta, hess_ok = _solve_normal_equations(
            n, owner, _quadratic_features(d), delta, minimum_neighbours(m, True)
        )
        gradient = np.where(hess_ok[:, None], theta[:, :m], gradient)
        hess = np.where(hess_ok[:, None, None], _hessian_from_parameters(theta, m), hess)
    return FieldEstimate(gradient, hess, grad_ok | hess_ok, hess_ok)
