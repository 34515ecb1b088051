"""Gain-scheduled controllers as data: matrices on a parameter grid (continuous time) or at polytope vertices (discrete time)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from cfswarm.lpv.scheduling import SchedulingRange
from cfswarm.lpv.state_space import StateSpace


@dataclass(frozen=True)
class GriddedController:
    """K(rho, rho_dot) with matrices stored at grid points and interpolated linearly between them (2.12).

    A: (G, n, n), B: (G, n, n_e), C: (G, n_u, n), D: (G, n_u, n_e) at grid: (G,);
    A_rate: (G, n, n) with A_K(rho, rho_dot) = A(rho) + rho_dot A_rate(rho) (zero when the
    Lyapunov matrix that sets it is parameter independent, so no rate measurement is needed).
    """

    grid: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    A_rate: np.ndarray
    scheduling: SchedulingRange
    gamma: float

    @property
    def n_states(self) -> int:
        return int(self.A.shape[1])

    @property
    def needs_rate(self) -> bool:
        return bool(np.any(self.A_rate != 0.0))

    def frozen(self, rho: float, rho_rate: float = 0.0) -> StateSpace:
        """The LTI controller at one parameter value (and rate), interpolated between grid points."""
        weights = self.scheduling.interpolation_weights(self.grid, np.array([rho]))[0]
        return StateSpace(
            A=np.tensordot(weights, self.A + rho_rate * self.A_rate, axes=1),
            B=np.tensordot(weights, self.B, axes=1),
            C=np.tensordot(weights, self.C, axes=1),
            D=np.tensordot(weights, self.D, axes=1),
        )

    def sampled(self, sample_time: float) -> "SampledController":
        """The controller discretised exactly (zero-order hold) at every grid point, for a fixed-step simulation."""
        n, n_e = self.n_states, self.B.shape[2]
        Ad = np.empty_like(self.A)
        Bd = np.empty_like(self.B)
        for g in range(self.grid.size):
            block = np.zeros((n + n_e, n + n_e))
            block[:n, :n] = self.A[g] * sample_time
            block[:n, n:] = self.B[g] * sample_time
            exponential = expm(block)
            Ad[g], Bd[g] = exponential[:n, :n], exponential[:n, n:]
        return SampledController(self.grid, Ad, Bd, self.C.copy(), self.D.copy(), self.scheduling, sample_time)

    def save(self, path: str | Path) -> None:
        """Write the controller matrices as a .npz data file (the cache in firmware_params/lpv/)."""
        np.savez(
            path,
            grid=self.grid,
            A=self.A,
            B=self.B,
            C=self.C,
            D=self.D,
            A_rate=self.A_rate,
            scheduling=np.array([self.scheduling.low, self.scheduling.high, self.scheduling.rate_bound]),
            scheduling_name=np.array(self.scheduling.name),
            gamma=np.array(self.gamma),
        )

    @staticmethod
    def load(path: str | Path) -> "GriddedController":
        """Read a controller written by `save`."""
        with np.load(path) as data:
            low, high, rate = (float(v) for v in data["scheduling"])
            return GriddedController(
                grid=data["grid"],
                A=data["A"],
                B=data["B"],
                C=data["C"],
                D=data["D"],
                A_rate=data["A_rate"],
                scheduling=SchedulingRange(str(data["scheduling_name"]), low, high, rate),
                gamma=float(data["gamma"]),
            )


@dataclass(frozen=True)
class SampledController:
    """A gridded controller in discrete time at one sample time, run for N agents at once.

    A: (G, n, n), B: (G, n, n_e), C: (G, n_u, n), D: (G, n_u, n_e) at grid: (G,).
    """

    grid: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    scheduling: SchedulingRange
    sample_time: float

    @property
    def n_states(self) -> int:
        return int(self.A.shape[1])

    def matrices(self, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per-agent interpolated (A, B, C, D) at rho (N,): (N, n, n), (N, n, n_e), (N, n_u, n), (N, n_u, n_e)."""
        weights = self.scheduling.interpolation_weights(self.grid, rho)
        return tuple(np.einsum("kg,gij->kij", weights, matrix) for matrix in (self.A, self.B, self.C, self.D))

    def step(self, states: np.ndarray, errors: np.ndarray, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Controls u = C x_K + D e (N, n_u) and next states x_K(k+1) = A x_K + B e (N, n), scheduled on rho (N,)."""
        A, B, C, D = self.matrices(rho)
        controls = np.einsum("kij,kj->ki", C, states) + np.einsum("kij,kj->ki", D, errors)
        return controls, np.einsum("kij,kj->ki", A, states) + np.einsum("kij,kj->ki", B, errors)


@dataclass(frozen=True)
class PolytopicController:
    """K(theta) = sum_i alpha_i(theta) K_i, a discrete-time controller interpolating its vertex matrices (Algorithm 1, step 3).

    A: (V, n, n), B: (V, n, n_e), C: (V, n_u, n), D: (V, n_u, n_e) at the vertices of `scheduling`.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    scheduling: SchedulingRange
    sample_time: float
    gamma: float

    def frozen(self, theta: float) -> StateSpace:
        """The LTI controller at one parameter value, by convex combination of the vertex controllers."""
        alpha = self.scheduling.convex_coordinates(np.array([theta]))[0]
        return StateSpace(
            A=np.tensordot(alpha, self.A, axes=1),
            B=np.tensordot(alpha, self.B, axes=1),
            C=np.tensordot(alpha, self.C, axes=1),
            D=np.tensordot(alpha, self.D, axes=1),
            sample_time=self.sample_time,
        )
