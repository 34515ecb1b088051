"""Least-squares field gradient and Hessian from neighbours' measurements (Algorithms 2 and 3, (5.29)-(5.35)).

Each agent i fits the Taylor model Psi_j - Psi_i = d_ij' g_i + d_ij' H_i d_ij / 2 (5.29) to its
neighbours j. The normal equations (5.31) are accumulated over the pair list (memory O(pairs),
not O(N^2)), equilibrated, and solved per agent through an eigen-decomposition, which is also
the rank and conditioning check; all of it in one compiled pass, since a tick of a few agents
would otherwise be numpy's per-call overhead. Agents whose neighbourhood is too small or degenerate get
the thesis's fallbacks: gradient 0 (Algorithm 3 step 2); where a Hessian was asked for and cannot be
fitted, Hessian 0 (Algorithm 2 step 2) and the gradient-only fit; where none was asked for, the
identity stands in for the Hessian (section 5.4). An agent may also bring its previous estimate as a
prior (a Levenberg-Marquardt term), which keeps what this tick's readings cannot show.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cfswarm.jit import inlined_kernel, kernel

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


@inlined_kernel
def _features(d, width, out):
    """Row of Phi_i (5.30) for one difference d (m,): [d, d_k d_l (k <= l), halved on the diagonal]."""
    m = d.shape[0]
    for k in range(m):
        out[k] = d[k]
    if width == m:
        return
    col = m
    for k in range(m):
        for l in range(k, m):
            out[col] = d[k] * d[l] * (0.5 if k == l else 1.0)
            col += 1


@inlined_kernel
def _unit_diagonal_eigh_2x2(b, values, vectors):
    """Eigen-decomposition of [[1, b], [b, 1]] (an equilibrated 2x2 normal matrix) into values (2,), vectors (2, 2).

    Ascending, without LAPACK: the eigenvalues are 1 - |b| and 1 + |b|, the eigenvectors
    (1, -sign b) and (1, sign b) over sqrt 2.
    """
    s = 1.0 if b >= 0.0 else -1.0
    h = math.sqrt(0.5)
    values[0] = 1.0 - abs(b)
    values[1] = 1.0 + abs(b)
    vectors[0, 0] = h
    vectors[0, 1] = h
    vectors[1, 0] = -s * h
    vectors[1, 1] = s * h


@inlined_kernel
def _accumulate(positions, psi, pairs, width, local, normal, rhs, counts):
    """Add every pair's rows of Phi_i (5.30) to the normal equations and right-hand sides of both its agents.

    With `local` each row is weighted 1 / |d|^2, i.e. divided by |d|: every pair then counts as one
    directional derivative, and near points (an agent's own earlier samples) weigh as much as far ones.
    """
    m = positions.shape[1]
    d = np.empty(m)
    phi = np.empty(width)
    flip = np.ones(width)  # phi(-d) = flip * phi(d): the linear features change sign, the quadratic ones do not
    flip[:m] = -1.0
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        for k in range(m):
            d[k] = positions[j, k] - positions[i, k]
        _features(d, width, phi)
        delta = psi[j] - psi[i]  # seen from i; j sees -d and -delta
        squared = 0.0
        for k in range(m):
            squared += d[k] * d[k]
        weight = _row_weight(squared, local)
        counts[i] += 1
        counts[j] += 1
        for a in range(width):
            term = weight * phi[a] * delta
            rhs[i, a] += term
            rhs[j, a] -= flip[a] * term
            for b in range(a, width):
                term = weight * phi[a] * phi[b]
                normal[i, a, b] += term
                normal[j, a, b] += flip[a] * flip[b] * term


@inlined_kernel
def _row_weight(squared, local):
    """A pair's weight from its squared distance: 1 / |d|^2 for a local fit (0 for coincident points, which carry
    no slope), else 1."""
    if not local:
        return 1.0
    return 1.0 / squared if squared > 0.0 else 0.0


@inlined_kernel
def _accumulate_planar_gradient(positions, psi, pairs, local, normal, rhs, counts):
    """_accumulate for the gradient-only fit in the plane, the flight experiment's, in scalars: twice as fast.

    Both agents of a pair get the same terms there (d and delta both change sign), as
    _accumulate's flips give them, bit for bit.
    """
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        dx = positions[j, 0] - positions[i, 0]
        dy = positions[j, 1] - positions[i, 1]
        delta = psi[j] - psi[i]
        weight = _row_weight(dx * dx + dy * dy, local)
        xx = weight * dx * dx
        xy = weight * dx * dy
        yy = weight * dy * dy
        bx = weight * dx * delta
        by = weight * dy * delta
        counts[i] += 1
        counts[j] += 1
        for agent in (i, j):
            rhs[agent, 0] += bx
            rhs[agent, 1] += by
            normal[agent, 0, 0] += xx
            normal[agent, 0, 1] += xy
            normal[agent, 1, 1] += yy


@kernel
def _fit_kernel(positions, psi, pairs, width, needed, max_condition, local, prior, prior_ok, prior_weight, theta, ok):
    """Accumulate the normal equations per agent over the pairs, equilibrate, and solve them by eigh.

    Where prior_ok, the agent's previous estimate prior (rows, width) joins as a Levenberg-Marquardt
    term prior_weight * diag(normal): data leave it alone only in directions they do not see. An
    agent is ok with at least `needed` neighbours, no empty feature column and a condition
    number of its equilibrated normal matrix below max_condition; otherwise theta stays 0.
    """
    n, m = positions.shape
    normal = np.zeros((n, width, width))
    rhs = np.zeros((n, width))
    counts = np.zeros(n, dtype=np.int64)
    if m == 2 and width == 2:
        _accumulate_planar_gradient(positions, psi, pairs, local, normal, rhs, counts)
    else:
        _accumulate(positions, psi, pairs, width, local, normal, rhs, counts)
    for i in range(n):
        for a in range(width):
            for b in range(a + 1, width):
                normal[i, b, a] = normal[i, a, b]
    if prior_weight > 0.0:
        for i in range(prior_ok.shape[0]):
            if prior_ok[i]:
                for a in range(width):
                    rhs[i, a] += prior_weight * normal[i, a, a] * prior[i, a]
                    normal[i, a, a] *= 1.0 + prior_weight
    scale = np.empty(width)
    equilibrated = np.empty((width, width))
    eigenvalues = np.empty(width)
    eigenvectors = np.empty((width, width))
    for i in range(n):
        if counts[i] < needed:
            continue
        degenerate = False
        for a in range(width):
            if normal[i, a, a] <= 0.0:
                degenerate = True
            else:
                scale[a] = 1.0 / math.sqrt(normal[i, a, a])
        if degenerate:
            continue
        for a in range(width):
            for b in range(width):
                equilibrated[a, b] = normal[i, a, b] * scale[a] * scale[b]
        if width == 2:
            _unit_diagonal_eigh_2x2(equilibrated[0, 1], eigenvalues, eigenvectors)
        else:
            eigenvalues, eigenvectors = np.linalg.eigh(equilibrated)
        if not eigenvalues[0] > eigenvalues[width - 1] / max_condition:
            continue
        ok[i] = True
        for k in range(width):
            projected = 0.0
            for a in range(width):
                projected += eigenvectors[a, k] * rhs[i, a] * scale[a]
            projected /= eigenvalues[k]
            for a in range(width):
                theta[i, a] += eigenvectors[a, k] * projected
        for a in range(width):
            theta[i, a] *= scale[a]


def estimate_field(positions: np.ndarray, psi: np.ndarray, pairs: np.ndarray, hessian: bool) -> FieldEstimate:
    """Gradient (and Hessian when asked) at every agent from its neighbours (positions (N, m), psi (N,)).

    pairs (P, 2) are the communication links; both directions are used. With `hessian` the
    full quadratic model of Algorithm 2 is fitted where the neighbourhood allows, and elsewhere the
    gradient-only fit of Algorithm 3 with Hessian 0 (Algorithm 2 step 2: an identity stand-in
    would feed the level-monitoring law (5.21) a curvature of 1 / m across the curve).
    Without `hessian` the Hessian is the identity of section 5.4.
    """
    n, m = positions.shape
    gradient = np.empty((n, m))
    hess = np.empty((n, m, m))
    gradient_ok = np.empty(n, dtype=bool)
    hessian_ok = np.empty(n, dtype=bool)
    no_prior = np.zeros(0, dtype=bool)
    estimate_into(np.ascontiguousarray(positions, dtype=float), np.ascontiguousarray(psi, dtype=float),
                  np.ascontiguousarray(pairs), hessian, minimum_neighbours(m, False), minimum_neighbours(m, True),
                  False, np.zeros((0, m)), np.zeros((0, m, m)), no_prior, no_prior, 0.0, gradient, hess, gradient_ok,
                  hessian_ok)
    return FieldEstimate(gradient, hess, gradient_ok, hessian_ok)


@kernel
def estimate_into(positions, psi, pairs, hessian, gradient_needed, hessian_needed, local, prior_gradient, prior_hessian,
                  prior_gradient_ok, prior_hessian_ok, prior_weight, gradient, hess, gradient_ok, hessian_ok):
    """estimate_field into gradient (N, m), hess (N, m, m), gradient_ok and hessian_ok (N,); the compiled tick calls it.

    gradient_needed and hessian_needed are minimum_neighbours of the two fits; `local` weights each
    pair by 1 / |d|^2 (see _accumulate), for fits that include an agent's own earlier samples. The
    first rows of positions may carry a prior: their previous gradient (K, m) and Hessian (K, m, m)
    where prior_*_ok (K,), weighted by prior_weight (0: none, the thesis's fit).
    """
    n, m = positions.shape
    rows = prior_gradient_ok.shape[0]
    width = m + m * (m + 1) // 2
    prior_linear = np.zeros((rows, m))
    prior_theta = np.zeros((rows, width))
    for i in range(rows):
        col = m
        for k in range(m):
            prior_linear[i, k] = prior_gradient[i, k]
            prior_theta[i, k] = prior_gradient[i, k]
            for l in range(k, m):
                prior_theta[i, col] = prior_hessian[i, k, l]
                col += 1
    linear = np.zeros((n, m))
    linear_ok = np.zeros(n, dtype=np.bool_)
    _fit_kernel(positions, psi, pairs, m, gradient_needed, MAX_CONDITION, local, prior_linear, prior_gradient_ok,
                prior_weight, linear, linear_ok)
    theta = np.zeros((n, width))
    hessian_ok[:] = False
    if hessian:
        _fit_kernel(positions, psi, pairs, width, hessian_needed, MAX_CONDITION, local, prior_theta, prior_hessian_ok,
                    prior_weight, theta, hessian_ok)
    for i in range(n):
        gradient_ok[i] = linear_ok[i] or hessian_ok[i]
        for k in range(m):
            gradient[i, k] = theta[i, k] if hessian_ok[i] else linear[i, k]
            for l in range(m):
                hess[i, k, l] = 1.0 if k == l and not hessian else 0.0
        if hessian_ok[i]:
            col = m
            for k in range(m):
                for l in range(k, m):
                    hess[i, k, l] = theta[i, col]
                    hess[i, l, k] = theta[i, col]
                    col += 1
