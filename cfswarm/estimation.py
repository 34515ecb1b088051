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
from typing import NamedTuple

import numpy as np

from cfswarm.jit import inlined_kernel, kernel

MAX_CONDITION = 1e4  # of the equilibrated normal matrix, i.e. 100 on the data matrix Phi_i: beyond it
# (a nearly collinear neighbourhood) measurement noise is amplified more than a hundredfold and
# the thesis's fallback is the safer answer


class FieldEstimate(NamedTuple):
    """gradient (N, m), hessian (N, m, m); *_ok (N,) say where the estimate (not a fallback) is used."""

    gradient: np.ndarray
    hessian: np.ndarray
    gradient_ok: np.ndarray
    hessian_ok: np.ndarray


class FitPoints(NamedTuple):
    """What a fit sees: points (N, m), the signed field's values there (N,), and the pairs (P, 2) it differences."""

    positions: np.ndarray
    psi: np.ndarray
    pairs: np.ndarray


class FitOptions(NamedTuple):
    """How the fit runs: with the Hessian, the neighbours each fit needs (minimum_neighbours), `local` weighting
    (see _accumulate) and the weight of a prior estimate (0: none, the thesis's fit)."""

    hessian: bool
    gradient_needed: int
    hessian_needed: int
    local: bool
    prior_weight: float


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
def _accumulate(points, width, local, normal, rhs, counts):
    """Add every pair's rows of Phi_i (5.30) to the normal equations and right-hand sides of both its agents.

    With `local` each row is weighted 1 / |d|^2, i.e. divided by |d|: every pair then counts as one
    directional derivative, and near points (an agent's own earlier samples) weigh as much as far ones.
    """
    positions = points.positions
    psi = points.psi
    pairs = points.pairs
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
def _accumulate_planar_gradient(points, local, normal, rhs, counts):
    """_accumulate for the gradient-only fit in the plane, the flight experiment's, in scalars: twice as fast.

    Both agents of a pair get the same terms there (d and delta both change sign), as
    _accumulate's flips give them, bit for bit.
    """
    positions = points.positions
    psi = points.psi
    pairs = points.pairs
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
def _fit_kernel(points, width, needed, local, prior, prior_ok, prior_weight, theta, ok):
    """Accumulate the normal equations per agent over the pairs of points (FitPoints), equilibrate, solve them by eigh.

    Where prior_ok, the agent's previous estimate prior (rows, width) joins as a Levenberg-Marquardt
    term prior_weight * diag(normal): data leave it alone only in directions they do not see. An
    agent is ok with at least `needed` neighbours, no empty feature column and a condition
    number of its equilibrated normal matrix below MAX_CONDITION; otherwise theta stays 0.
    """
    n, m = points.positions.shape
    normal = np.zeros((n, width, width))
    rhs = np.zeros((n, width))
    counts = np.zeros(n, dtype=np.int64)
    if m == 2 and width == 2:
        _accumulate_planar_gradient(points, local, normal, rhs, counts)
    else:
        _accumulate(points, width, local, normal, rhs, counts)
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
        if not eigenvalues[0] > eigenvalues[width - 1] / MAX_CONDITION:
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
    points = FitPoints(np.ascontiguousarray(positions, dtype=float), np.ascontiguousarray(psi, dtype=float),
                       np.ascontiguousarray(pairs))
    options = FitOptions(hessian, minimum_neighbours(m, False), minimum_neighbours(m, True), False, 0.0)
    out = empty_estimate(n, m)
    estimate_into(points, options, empty_estimate(0, m), out)
    return out


def empty_estimate(n: int, m: int) -> FieldEstimate:
    """An uninitialised FieldEstimate of n agents in m dimensions: the buffers estimate_into fills, or no prior."""
    return FieldEstimate(np.empty((n, m)), np.empty((n, m, m)), np.empty(n, dtype=bool), np.empty(n, dtype=bool))


@kernel
def estimate_into(points, options, prior, out):
    """estimate_field of points (FitPoints) with options (FitOptions) into out (FieldEstimate, N rows); the tick calls it.

    `options.local` weights each pair by 1 / |d|^2 (see _accumulate), for fits that include an
    agent's own earlier samples. The first K rows of points may carry a prior (FieldEstimate, K
    rows: their previous gradient and Hessian where its *_ok), weighted by options.prior_weight.
    """
    n, m = points.positions.shape
    rows = prior.gradient_ok.shape[0]
    width = m + m * (m + 1) // 2
    prior_linear = np.zeros((rows, m))
    prior_theta = np.zeros((rows, width))
    for i in range(rows):
        col = m
        for k in range(m):
            prior_linear[i, k] = prior.gradient[i, k]
            prior_theta[i, k] = prior.gradient[i, k]
            for l in range(k, m):
                prior_theta[i, col] = prior.hessian[i, k, l]
                col += 1
    linear = np.zeros((n, m))
    linear_ok = np.zeros(n, dtype=np.bool_)
    _fit_kernel(points, m, options.gradient_needed, options.local, prior_linear, prior.gradient_ok,
                options.prior_weight, linear, linear_ok)
    theta = np.zeros((n, width))
    hessian_ok = out.hessian_ok
    hessian_ok[:] = False
    if options.hessian:
        _fit_kernel(points, width, options.hessian_needed, options.local, prior_theta, prior.hessian_ok,
                    options.prior_weight, theta, hessian_ok)
    for i in range(n):
        out.gradient_ok[i] = linear_ok[i] or hessian_ok[i]
        for k in range(m):
            out.gradient[i, k] = theta[i, k] if hessian_ok[i] else linear[i, k]
            for l in range(m):
                out.hessian[i, k, l] = 1.0 if k == l and not options.hessian else 0.0
        if hessian_ok[i]:
            col = m
            for k in range(m):
                for l in range(k, m):
                    out.hessian[i, k, l] = theta[i, col]
                    out.hessian[i, l, k] = theta[i, col]
                    col += 1
