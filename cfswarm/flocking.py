"""Olfati-Saber flocking primitives: sigma-norm (5.5), bump (5.7), adjacency (5.6), pairwise action (5.3)-(5.4).

The numpy functions take arrays of pair differences z: (P, m) and return per-pair values (the
specification, plots and tests use them). The control tick uses `interaction_into` (and
`PairPotential.interaction` around it), which evaluates the same terms in one compiled pass over
the pair list and sums them per agent: at a few agents numpy's per-call overhead, not
arithmetic, would dominate the tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from cfswarm.jit import inlined_kernel, kernel


def sigma_norm(z: np.ndarray, epsilon: float) -> np.ndarray:
    """||z||_sigma = (sqrt(1 + eps ||z||^2) - 1) / eps (5.5), over the last axis; smooth at 0 unlike ||z||."""
    return (np.sqrt(1.0 + epsilon * np.sum(z * z, axis=-1)) - 1.0) / epsilon


def sigma_norm_of_scalar(distance: float | np.ndarray, epsilon: float) -> float | np.ndarray:
    """The sigma-norm of a vector of the given Euclidean length (used for ||d||_sigma and ||r||_sigma)."""
    return (np.sqrt(1.0 + epsilon * np.square(distance)) - 1.0) / epsilon


def sigma_gradient(z: np.ndarray, epsilon: float) -> np.ndarray:
    """d||z||_sigma / dz = z / sqrt(1 + eps ||z||^2), the 'sigma-epsilon' direction n_ij of the pairwise force."""
    return z / np.sqrt(1.0 + epsilon * np.sum(z * z, axis=-1, keepdims=True))


def bump(s: np.ndarray, h: float) -> np.ndarray:
    """rho_h(s) (5.7): 1 on [0, h), a half-cosine down to 0 on [h, 1], 0 beyond; C^1 smooth."""
    s = np.asarray(s, dtype=float)
    inner = 0.5 * (1.0 + np.cos(np.pi * (s - h) / (1.0 - h)))
    return np.where(s < h, 1.0, np.where(s <= 1.0, inner, 0.0)) * (s >= 0.0)


def sigma1(z: np.ndarray) -> np.ndarray:
    """The uneven sigmoid z / sqrt(1 + z^2) of the action function."""
    return z / np.sqrt(1.0 + z * z)


class LatticeGains(NamedTuple):
    """The alpha-lattice's constants of (5.3)-(5.7) as the compiled pair kernel takes them (see PairPotential)."""

    epsilon: float
    h: float
    a: float
    b: float
    c0: float
    d_sigma: float
    r_sigma: float


@dataclass(frozen=True)
class PairPotential:
    """The pairwise potential psi_alpha of (5.4) through its action phi_alpha = d psi_alpha / d s.

    phi_alpha(s) = rho_h(s / r_s) * phi(s - d_s), phi(z) = ((a + b) sigma1(z + c0) + (a - b)) / 2,
    c0 = |a - b| / sqrt(4ab): zero at s = d_s (the desired spacing), repulsive below, attractive
    up to r_s and cut off beyond. With d = r the attractive part vanishes: purely repulsive (Fig. 5.2).
    """

    d: float
    r: float
    epsilon: float
    h: float
    a: float
    b: float

    @cached_property
    def d_sigma(self) -> float:
        return float(sigma_norm_of_scalar(self.d, self.epsilon))

    @cached_property
    def r_sigma(self) -> float:
        return float(sigma_norm_of_scalar(self.r, self.epsilon))

    @cached_property
    def c0(self) -> float:
        """The shift |a - b| / sqrt(4ab) that puts phi's zero at s = d_s."""
        return float(abs(self.a - self.b) / np.sqrt(4.0 * self.a * self.b))

    @cached_property
    def lattice(self) -> LatticeGains:
        """The potential's constants as the compiled kernels take them."""
        return LatticeGains(self.epsilon, self.h, self.a, self.b, self.c0, self.d_sigma, self.r_sigma)

    def action(self, s: np.ndarray) -> np.ndarray:
        """phi_alpha(s) for sigma-distances s (P,): negative = repulsion, positive = attraction."""
        phi = 0.5 * ((self.a + self.b) * sigma1(s - self.d_sigma + self.c0) + (self.a - self.b))
        return bump(s / self.r_sigma, self.h) * phi

    def adjacency(self, z: np.ndarray) -> np.ndarray:
        """a_ij = rho_h(||q_j - q_i||_sigma / ||r||_sigma) (5.6) for pair differences z (P, m)."""
        return bump(sigma_norm(z, self.epsilon) / self.r_sigma, self.h)

    def force(self, z: np.ndarray) -> np.ndarray:
        """-grad_{q_i} psi_alpha(||q_j - q_i||_sigma) = phi_alpha(s) n_ij for z = q_j - q_i (P, m)."""
        s = sigma_norm(z, self.epsilon)
        return self.action(s)[:, None] * sigma_gradient(z, self.epsilon)

    def interaction(self, x: np.ndarray, v: np.ndarray, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per-agent sum of phi_alpha n_ij + a_ij (p_j - p_i) over pairs (P, 2) (the first two terms of (5.3)).

        x, v: (K, m) positions and velocities; returns u (K, m) and the adjacency a_ij (P,) of each pair.
        """
        u = np.zeros(x.shape)
        weights = np.empty(pairs.shape[0])
        interaction_into(
            np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(v, dtype=float), np.ascontiguousarray(pairs),
            self.lattice, u, weights,
        )
        return u, weights

    def potential(self, s: np.ndarray, samples: int = 2048) -> np.ndarray:
        """psi_alpha(s) = integral of phi_alpha from d_s (where it is zero) to s; for plots and tests."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        grid = np.linspace(0.0, max(float(s.max()), self.r_sigma) * 1.05, samples)
        phi = self.action(grid)
        cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (phi[1:] + phi[:-1]) * np.diff(grid))])
        at_d = np.interp(self.d_sigma, grid, cumulative)
        return np.interp(s, grid, cumulative) - at_d


@inlined_kernel
def _bump_scalar(s: float, h: float) -> float:
    """rho_h(s) of (5.7) for one value."""
    if s < 0.0 or s > 1.0:
        return 0.0
    if s < h:
        return 1.0
    return 0.5 * (1.0 + math.cos(math.pi * (s - h) / (1.0 - h)))


@kernel
def interaction_into(x, v, pairs, lattice, u, weights):
    """u (K, m) += the pair sums of (5.3), weights (P,) := a_ij; one pass over the pairs (the compiled tick calls it)."""
    m = x.shape[1]
    epsilon = lattice.epsilon
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        squared = 0.0
        for k in range(m):
            dz = x[j, k] - x[i, k]
            squared += dz * dz
        root = math.sqrt(1.0 + epsilon * squared)
        s = (root - 1.0) / epsilon
        weight = _bump_scalar(s / lattice.r_sigma, lattice.h)
        shifted = s - lattice.d_sigma + lattice.c0
        phi = 0.5 * ((lattice.a + lattice.b) * shifted / math.sqrt(1.0 + shifted * shifted) + (lattice.a - lattice.b))
        along = weight * phi / root  # phi_alpha(s) times the length of n_ij = z / root
        weights[p] = weight
        for k in range(m):
            term = along * (x[j, k] - x[i, k]) + weight * (v[j, k] - v[i, k])
            u[i, k] += term
            u[j, k] -= term
