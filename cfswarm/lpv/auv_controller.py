"""Gain-scheduled controllers over several parameters: matrices on a tensor grid, interpolated multilinearly, run for N agents."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from cfswarm.lpv.auv_parameters import ParameterGrid
from cfswarm.lpv.state_space import StateSpace


@dataclass(frozen=True)
class ScheduledController:
    """K(rho) with A: (G, n, n), B: (G, n, n_e), C: (G, n_u, n) at the G points of `grid` (strictly proper, D_K = 0).

    Built from constant Lyapunov matrices, so it needs no measurement of the parameters' rates.
    """

    grid: ParameterGrid
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    gamma: float

    @property
    def n_states(self) -> int:
        return int(self.A.shape[1])

    def frozen(self, rho: np.ndarray) -> StateSpace:
        """The LTI controller at one parameter vector rho (k,), interpolated between grid points."""
        weights = self.grid.weights(np.asarray(rho, dtype=float)[None, :])[0]
        C = np.tensordot(weights, self.C, axes=1)
        return StateSpace(np.tensordot(weights, self.A, axes=1), np.tensordot(weights, self.B, axes=1), C,
                          np.zeros((C.shape[0], self.B.shape[2])))

    def sampled(self, sample_time: float) -> "SampledScheduledController":
        """The controller discretised exactly (zero-order hold) at every grid point."""
        n, n_e = self.n_states, self.B.shape[2]
        Ad, Bd = np.empty_like(self.A), np.empty_like(self.B)
        for g in range(self.A.shape[0]):
            block = np.zeros((n + n_e, n + n_e))
            block[:n, :n] = self.A[g] * sample_time
            block[:n, n:] = self.B[g] * sample_time
            exponential = expm(block)
            Ad[g], Bd[g] = exponential[:n, :n], exponential[:n, n:]
        return SampledScheduledController(self.grid, Ad, Bd, self.C.copy(), sample_time)

    def arrays(self, prefix: str) -> dict[str, np.ndarray]:
        """The controller as named arrays for an .npz file, every name starting with prefix."""
        arrays = {f"{prefix}_A": self.A, f"{prefix}_B": self.B, f"{prefix}_C": self.C, f"{prefix}_gamma": np.array(self.gamma)}
        arrays[f"{prefix}_names"] = np.array(self.grid.names)
        for j, axis in enumerate(self.grid.axes):
            arrays[f"{prefix}_axis{j}"] = axis
        return arrays

    @staticmethod
    def from_arrays(data: dict | np.lib.npyio.NpzFile, prefix: str) -> "ScheduledController":
        """Read a controller written by `arrays`."""
        names = tuple(str(name) for name in data[f"{prefix}_names"])
        grid = ParameterGrid(names, tuple(np.asarray(data[f"{prefix}_axis{j}"]) for j in range(len(names))))
        return ScheduledController(grid, np.asarray(data[f"{prefix}_A"]), np.asarray(data[f"{prefix}_B"]),
                                   np.asarray(data[f"{prefix}_C"]), float(data[f"{prefix}_gamma"]))


@dataclass(frozen=True)
class SampledScheduledController:
    """A scheduled controller in discrete time at one sample time: A (G, n, n), B (G, n, n_e), C (G, n_u, n)."""

    grid: ParameterGrid
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    sample_time: float

    @property
    def n_states(self) -> int:
        return int(self.A.shape[1])

    def step(self, states: np.ndarray, errors: np.ndarray, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Controls u = C x_K (N, n_u) and next states A x_K + B e (N, n) for errors (N, n_e), scheduled on rho (N, k)."""
        weights = self.grid.weights(rho)  # (N, G)
        n_agents = weights.shape[0]
        A, B, C = ((weights @ m.reshape(m.shape[0], -1)).reshape((n_agents,) + m.shape[1:]) for m in (self.A, self.B, self.C))
        controls = (C @ states[:, :, None])[:, :, 0]
        return controls, (A @ states[:, :, None] + B @ errors[:, :, None])[:, :, 0]
