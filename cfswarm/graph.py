"""The swarm's interaction graph: neighbour pairs within a range (compiled all-pairs or cKDTree), adjacency, Laplacian, lambda_2."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from scipy.spatial import cKDTree

from cfswarm.jit import inlined_kernel, kernel

DENSE_EIGEN_LIMIT = 400


SMALL_SWARM = 256  # up to this, compiled all-pairs search beats building a k-d tree (crossover near 400)
NO_PAIRS = np.zeros((0, 2), dtype=np.intp)
NO_PAIRS.setflags(write=False)


@lru_cache(maxsize=64)
def all_pairs(n: int) -> np.ndarray:
    """Every index pair (P, 2) with i < j among n agents (cached: the tick of a small swarm reuses it)."""
    i, j = np.triu_indices(n, k=1)
    pairs = np.stack([i, j], axis=1).astype(np.intp)
    pairs.setflags(write=False)
    return pairs


def neighbour_pairs(positions: np.ndarray, radius: float) -> np.ndarray:
    """Index pairs (P, 2) with i < j of agents within `radius` of each other (5.2); positions (N, m).

    radius = inf means everyone hears everyone (the flight experiment's broadcast). The result
    is always read-only, so the compiled tick sees one array type whichever branch made it.
    """
    n = positions.shape[0]
    if n < 2:
        return NO_PAIRS
    if math.isinf(radius):
        return all_pairs(n)
    if n > SMALL_SWARM:
        pairs = cKDTree(positions).query_pairs(radius, output_type="ndarray").astype(np.intp)
    else:
        pairs = np.empty((n * (n - 1) // 2, 2), dtype=np.intp)
        pairs = pairs[:_pairs_within(np.ascontiguousarray(positions, dtype=float), radius * radius, pairs)]
    pairs.setflags(write=False)
    return pairs


@inlined_kernel
def squared_distance(positions, i, j):
    """|x_j - x_i|^2 of two rows of positions (N, m)."""
    squared = 0.0
    for k in range(positions.shape[1]):
        dz = positions[j, k] - positions[i, k]
        squared += dz * dz
    return squared


@kernel
def _pairs_within(positions, squared_radius, out):
    """Write the pairs i < j at most sqrt(squared_radius) apart into out (in row order); returns how many."""
    n = positions.shape[0]
    count = 0
    for i in range(n):
        for j in range(i + 1, n):
            if squared_distance(positions, i, j) <= squared_radius:
                out[count, 0] = i
                out[count, 1] = j
                count += 1
    return count


@kernel
def _closest_pair_kernel(positions):
    """(squared distance, i, j) of the closest pair i < j, the first in row order on a tie."""
    n = positions.shape[0]
    best = np.inf
    best_i = 0
    best_j = 1
    for i in range(n):
        for j in range(i + 1, n):
            squared = squared_distance(positions, i, j)
            if squared < best:
                best = squared
                best_i = i
                best_j = j
    return best, best_i, best_j


def closest_pair(positions: np.ndarray) -> tuple[float, int, int] | None:
    """The smallest distance between positions (N, m) and the pair (i, j) it belongs to; None below two."""
    n = positions.shape[0]
    if n < 2:
        return None
    if n <= SMALL_SWARM:
        squared, i, j = _closest_pair_kernel(np.ascontiguousarray(positions, dtype=float))
        return math.sqrt(squared), int(i), int(j)
    distances, neighbours = cKDTree(positions).query(positions, k=2)
    i = int(np.argmin(distances[:, 1]))
    return float(distances[i, 1]), i, int(neighbours[i, 1])


def adjacency_matrix(n: int, pairs: np.ndarray, weights: np.ndarray) -> np.ndarray | scipy.sparse.csr_matrix:
    """Symmetric adjacency (N, N) from pairs (P, 2) and weights a_ij (P,): dense for small swarms, sparse beyond."""
    if n <= DENSE_EIGEN_LIMIT:
        dense = np.zeros((n, n))
        dense[pairs[:, 0], pairs[:, 1]] = weights
        dense[pairs[:, 1], pairs[:, 0]] = weights
        return dense
    rows = np.concatenate([pairs[:, 0], pairs[:, 1]])
    cols = np.concatenate([pairs[:, 1], pairs[:, 0]])
    data = np.concatenate([weights, weights])
    return scipy.sparse.csr_matrix((data, (rows, cols)), shape=(n, n))


def laplacian(adjacency: np.ndarray | scipy.sparse.spmatrix) -> np.ndarray | scipy.sparse.csr_matrix:
    """L = D - A of a weighted undirected graph (dense in, dense out; sparse in, sparse out)."""
    degree = np.asarray(adjacency.sum(axis=1)).ravel()
    if isinstance(adjacency, np.ndarray):
        return np.diag(degree) - adjacency
    return (scipy.sparse.diags(degree) - adjacency).tocsr()


def _extreme_eigenvalues(adjacency: np.ndarray | scipy.sparse.spmatrix) -> tuple[float, float]:
    """(lambda_2, lambda_max) of the Laplacian."""
    lap = laplacian(adjacency)
    if isinstance(lap, np.ndarray):
        values = np.linalg.eigvalsh(lap)
        return float(values[1]), float(values[-1])
    low = scipy.sparse.linalg.eigsh(lap, k=2, sigma=-1e-3, which="LM", return_eigenvectors=False)
    high = scipy.sparse.linalg.eigsh(lap, k=1, which="LA", return_eigenvectors=False)
    return float(np.sort(low)[1]), float(high[0])


def algebraic_connectivity(adjacency: np.ndarray | scipy.sparse.spmatrix) -> float:
    """lambda_2 of the Laplacian: > 0 exactly when the interaction graph is connected."""
    return 0.0 if adjacency.shape[0] < 2 else _extreme_eigenvalues(adjacency)[0]


def laplacian_norm(adjacency: np.ndarray | scipy.sparse.spmatrix) -> float:
    """||L||_2, the largest Laplacian eigenvalue (enters Theorem 5.1's bound)."""
    return 0.0 if adjacency.shape[0] < 2 else _extreme_eigenvalues(adjacency)[1]


def min_separation(positions: np.ndarray) -> float:
    """Smallest distance between any two agents (positions (N, m)); inf for fewer than two."""
    closest = closest_pair(positions)
    return float("inf") if closest is None else closest[0]
