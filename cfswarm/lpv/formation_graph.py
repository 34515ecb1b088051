"""The interaction graph of a formation: its normalized Laplacian (4.20) and the modal decomposition Z^-1 L Z = Lambda (4.12)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FormationGraph:
    """A directed graph given by whom each agent listens to; neighbours[i] lists agent indices (0-based) of agent i."""

    neighbours: tuple[tuple[int, ...], ...]

    def __post_init__(self) -> None:
        n = len(self.neighbours)
        for i, row in enumerate(self.neighbours):
            if i in row or len(set(row)) != len(row) or any(not 0 <= j < n for j in row):
                raise ValueError(f"agent {i + 1}: neighbours must be distinct other agents 1..{n}, got {[j + 1 for j in row]}")

    @property
    def n_agents(self) -> int:
        return len(self.neighbours)

    @property
    def leaders(self) -> tuple[int, ...]:
        """Agents that listen to nobody (zero rows of L), 0-based."""
        return tuple(i for i, row in enumerate(self.neighbours) if not row)

    def laplacian(self) -> np.ndarray:
        """(N, N) the normalized Laplacian L = I - D^-1 A, a row per agent (zero for an agent without neighbours)."""
        n = self.n_agents
        L = np.zeros((n, n))
        for i, row in enumerate(self.neighbours):
            if row:
                L[i, i] = 1.0
                L[i, list(row)] = -1.0 / len(row)
        return L

    def modes(self) -> "ModalDecomposition":
        """The eigen-decomposition of L, eigenvalues in ascending order."""
        return ModalDecomposition.of(self.laplacian())


@dataclass(frozen=True)
class ModalDecomposition:
    """L = Z Lambda Z^-1 with real eigenvalues lambda (N,) ascending; Z (N, N) has unit-norm columns."""

    eigenvalues: np.ndarray
    Z: np.ndarray

    @staticmethod
    def of(laplacian: np.ndarray) -> "ModalDecomposition":
        """Diagonalise L; refuse a Laplacian with complex eigenvalues or one that is not diagonalisable (4.12 needs both)."""
        values, vectors = np.linalg.eig(laplacian)
        if np.max(np.abs(values.imag)) > 1e-9 * max(1.0, np.max(np.abs(values))):
            raise ValueError("the Laplacian has complex eigenvalues; the modal design here is for real lambda")
        order = np.argsort(values.real, kind="stable")
        values, vectors = values.real[order], vectors.real[:, order]
        condition = np.linalg.cond(vectors)
        if not np.isfinite(condition) or condition > 1e8:
            raise ValueError(f"the Laplacian is not diagonalisable (kappa(Z) = {condition:.3g}); (4.12) needs Z^-1 L Z diagonal")
        return ModalDecomposition(values, vectors)

    @property
    def condition_number(self) -> float:
        """kappa(Z), the factor between modal and network l2 gains in Theorem 4.2."""
        return float(np.linalg.cond(self.Z))

    def lambda_2(self) -> float:
        """The second smallest eigenvalue (Fiedler)."""
        return float(self.eigenvalues[1])

    def lambda_max(self) -> float:
        return float(self.eigenvalues[-1])
