"""Continuous-time gridded LPV output-feedback synthesis with parameter-dependent Lyapunov matrices and rate bounds (Theorem 2.1)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from cfswarm.lpv.gridded_controller import GriddedController
from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport, negative_definite, positive_definite, solve
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant
from cfswarm.lpv.scheduling import PolynomialBasis, SchedulingRange

# Upper bound on X and Y in the controller-construction solve: without it, maximising the coupling
# margin drives them to infinity; 1e4 leaves room for the 1e-4 rad/s pole of W_s (3.12).
LYAPUNOV_BOUND = 1e4


@dataclass(frozen=True)
class ContinuousSynthesis:
    """The result of a gridded synthesis: optimal gamma, the controller (built at the backed-off gamma) and the solver reports."""

    gamma: float
    controller: GriddedController
    optimal_report: SolveReport
    controller_report: SolveReport


class _SynthesisLmis:
    """The decision variables and LMIs of the gridded synthesis for a fixed plant family, grid and bases.

    Variables: X(rho) = sum f_k X_k (the (1,1) block of the inverse closed-loop Lyapunov matrix),
    Y(rho) = sum g_k Y_k (the (1,1) block of the closed-loop Lyapunov matrix), and at each grid
    point the linearising controller variables K_A, B_hat, C_hat of the change of variables
    (strictly proper controller, D_K = 0 as in (2.17)).
    """

    def __init__(
        self,
        plants: list[GeneralizedPlant],
        grid: np.ndarray,
        scheduling: SchedulingRange,
        x_basis: PolynomialBasis,
        y_basis: PolynomialBasis,
    ):
        n = plants[0].n_states
        n_u, n_e = plants[0].n_controls, plants[0].n_measurements
        self.plants, self.grid, self.scheduling = plants, grid, scheduling
        self.x_basis, self.y_basis = x_basis, y_basis
        self.X_terms = [cp.Variable((n, n), symmetric=True) for _ in range(x_basis.degree + 1)]
        self.Y_terms = [cp.Variable((n, n), symmetric=True) for _ in range(y_basis.degree + 1)]
        self.K_A = [cp.Variable((n, n)) for _ in grid]
        self.B_hat = [cp.Variable((n, n_e)) for _ in grid]
        self.C_hat = [cp.Variable((n_u, n)) for _ in grid]

    def X(self, rho: float) -> cp.Expression:
        return sum(v * t for v, t in zip(self.x_basis.values(rho), self.X_terms, strict=True))

    def Y(self, rho: float) -> cp.Expression:
        return sum(v * t for v, t in zip(self.y_basis.values(rho), self.Y_terms, strict=True))

    def X_slope(self, rho: float) -> cp.Expression:
        return sum(v * t for v, t in zip(self.x_basis.derivatives(rho), self.X_terms, strict=True))

    def Y_slope(self, rho: float) -> cp.Expression:
        return sum(v * t for v, t in zip(self.y_basis.derivatives(rho), self.Y_terms, strict=True))

    def constraints(self, gamma: cp.Expression | float) -> list[cp.Constraint]:
        """The LMIs of Theorem 2.1 in linearising variables, at every grid point and both rate extremes."""
        constraints = []
        for g, (plant, rho) in enumerate(zip(self.plants, self.grid, strict=True)):
            A, B1, B2, C1, C2 = plant.A, plant.B1, plant.B2, plant.C1, plant.C2
            D11, D12, D21 = plant.D11, plant.D12, plant.D21
            n, n_r, n_z = plant.n_states, B1.shape[1], C1.shape[0]
            X, Y = self.X(rho), self.Y(rho)
            K_A, B_hat, C_hat = self.K_A[g], self.B_hat[g], self.C_hat[g]
            constraints.append(positive_definite(cp.bmat([[X, np.eye(n)], [np.eye(n), Y]])))
            for rate in self.scheduling.rate_vertices():
                AX = A @ X + B2 @ C_hat
                YA = Y @ A + B_hat @ C2
                block = cp.bmat(
                    [
                        [AX + AX.T - rate * self.X_slope(rho), (K_A + A.T).T, B1, (C1 @ X + D12 @ C_hat).T],
                        [K_A + A.T, YA + YA.T + rate * self.Y_slope(rho), Y @ B1 + B_hat @ D21, C1.T],
                        [B1.T, (Y @ B1 + B_hat @ D21).T, -gamma * np.eye(n_r), D11.T],
                        [C1 @ X + D12 @ C_hat, C1, D11, -gamma * np.eye(n_z)],
                    ]
                )
                constraints.append(negative_definite(block))
        return constraints

    def controller(self, gamma: float) -> GriddedController:
        """The controller matrices at each grid point from the solved variables (the change of variables inverted).

        The closed-loop Lyapunov matrix has blocks X, Y with X Y + M N^T = I. With a constant X
        the factors M = I, N = I - Y X make the controller independent of rho_dot; otherwise
        N = I, M = I - X Y and A_K carries the rate term -Y_dot X M^-T (as M(rho, rho_dot) in (2.16)-(2.17)).
        """
        A_list, B_list, C_list, D_list, rate_list = [], [], [], [], []
        x_constant = self.x_basis.degree == 0
        for g, (plant, rho) in enumerate(zip(self.plants, self.grid, strict=True)):
            X = self.X(rho).value
            Y = self.Y(rho).value
            X, Y = 0.5 * (X + X.T), 0.5 * (Y + Y.T)
            n = X.shape[0]
            B_hat, C_hat, K_A = self.B_hat[g].value, self.C_hat[g].value, self.K_A[g].value
            core = K_A - Y @ plant.A @ X - B_hat @ plant.C2 @ X - Y @ plant.B2 @ C_hat
            if x_constant:
                N_inv = np.linalg.inv(np.eye(n) - Y @ X)
                A_K, B_K, C_K = N_inv @ core, N_inv @ B_hat, C_hat
                rate = np.zeros((n, n))
            else:
                M_T_inv = np.linalg.inv(np.eye(n) - Y @ X)
                Y_slope = self.Y_slope(rho).value if self.y_basis.degree > 0 else np.zeros((n, n))
                A_K, B_K, C_K = core @ M_T_inv, B_hat, C_hat @ M_T_inv
                rate = -Y_slope @ X @ M_T_inv
            A_list.append(A_K)
            B_list.append(B_K)
            C_list.append(C_K)
            D_list.append(np.zeros((plant.n_controls, plant.n_measurements)))
            rate_list.append(rate)
        return GriddedController(
            grid=self.grid,
            A=np.array(A_list),
            B=np.array(B_list),
            C=np.array(C_list),
            D=np.array(D_list),
            A_rate=np.array(rate_list),
            scheduling=self.scheduling,
            gamma=gamma,
        )


def synthesize_gridded(
    plant_at: Callable[[float], GeneralizedPlant],
    scheduling: SchedulingRange,
    grid: np.ndarray,
    x_basis: PolynomialBasis,
    y_basis: PolynomialBasis,
    gamma_backoff: float = 1.05,
    solver: str = DEFAULT_SOLVER,
) -> ContinuousSynthesis:
    """Minimise the induced L2 gain of F_l(P(rho), K(rho)) over gridded LPV controllers (2.14), Theorem 2.1.

    Two solves: the least gamma; then, at gamma_backoff x that gamma, the largest margin s with
    [X s I; s I Y] >= 0 (X, Y <= LYAPUNOV_BOUND I), which keeps I - X Y far from singular so the
    reconstructed controller is well conditioned. The controller is rebuilt from the linearising
    change of variables rather than the explicit formulas (2.16)-(2.17), which need the normalised
    plant (D11 = 0, D12 = [0 I], D21 = [0 I]^T) that the S/KS plant (D11 = [W_s(inf); 0]) is not.
    With a constant X the controller needs no measurement of the parameter's rate.
    """
    plants = [plant_at(float(rho)) for rho in grid]
    lmis = _SynthesisLmis(plants, grid, scheduling, x_basis, y_basis)
    gamma = cp.Variable(nonneg=True)
    advice = "no gain-scheduled controller meets these weights; relax W_s or W_ks, or narrow the scheduling range or rate bound"
    optimal = solve(cp.Problem(cp.Minimize(gamma), lmis.constraints(gamma)), "gridded LPV synthesis", solver, advice)
    gamma_opt = float(gamma.value)
    target = gamma_backoff * gamma_opt
    scale = cp.Variable(nonneg=True)
    n = plants[0].n_states
    coupling = [
        cp.bmat([[lmis.X(rho), scale * np.eye(n)], [scale * np.eye(n), lmis.Y(rho)]]) >> 0 for rho in grid
    ]
    bounded = [lmis.X(rho) << LYAPUNOV_BOUND * np.eye(n) for rho in grid]
    bounded += [lmis.Y(rho) << LYAPUNOV_BOUND * np.eye(n) for rho in grid]
    refined = solve(
        cp.Problem(cp.Maximize(scale), lmis.constraints(target) + coupling + bounded + [scale >= 1.0]),
        "gridded LPV controller construction",
        solver,
        advice,
    )
    return ContinuousSynthesis(gamma_opt, lmis.controller(target), optimal, refined)
