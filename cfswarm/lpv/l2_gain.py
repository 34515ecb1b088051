"""Induced L2 (l2) gain of LTI and gridded LPV systems by the bounded-real lemma, solved as LMIs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport, negative_definite, positive_definite, solve, symmetric_part
from cfswarm.lpv.scheduling import PolynomialBasis, SchedulingRange
from cfswarm.lpv.state_space import StateSpace


@dataclass(frozen=True)
class GainCertificate:
    """An upper bound gamma on the induced L2 (l2) gain, certified by the Lyapunov matrices found, and the solver's report."""

    gamma: float
    report: SolveReport


def _continuous_brl(system: StateSpace, P: cp.Expression, P_rate: cp.Expression | None, gamma: cp.Variable) -> cp.Expression:
    """The bounded-real LMI block [A^T P + P A + dP/dt, P B, C^T; *, -gamma I, D^T; *, *, -gamma I] (Theorem 2.1's performance part)."""
    A, B, C, D = system.A, system.B, system.C, system.D
    n_in, n_out = B.shape[1], C.shape[0]
    lyapunov = A.T @ P + P @ A + (P_rate if P_rate is not None else 0)
    return cp.bmat(
        [
            [lyapunov, P @ B, C.T],
            [B.T @ P, -gamma * np.eye(n_in), D.T],
            [C, D, -gamma * np.eye(n_out)],
        ]
    )


def _discrete_brl(system: StateSpace, P_now: cp.Expression, P_next: cp.Expression, gamma: cp.Variable) -> cp.Expression:
    """The discrete bounded-real LMI [P_k, 0, A^T P_k+1, C^T; 0, gamma I, B^T P_k+1, D^T; P_k+1 A, P_k+1 B, P_k+1, 0; C, D, 0, gamma I] > 0."""
    A, B, C, D = system.A, system.B, system.C, system.D
    n, n_in, n_out = A.shape[0], B.shape[1], C.shape[0]
    return cp.bmat(
        [
            [P_now, np.zeros((n, n_in)), A.T @ P_next, C.T],
            [np.zeros((n_in, n)), gamma * np.eye(n_in), B.T @ P_next, D.T],
            [P_next @ A, P_next @ B, P_next, np.zeros((n, n_out))],
            [C, D, np.zeros((n_out, n)), gamma * np.eye(n_out)],
        ]
    )


def lti_l2_gain(system: StateSpace, solver: str = DEFAULT_SOLVER) -> GainCertificate:
    """The H-infinity norm of a stable LTI system, continuous or discrete, as the least gamma of the bounded-real lemma."""
    n = system.n_states
    P = cp.Variable((n, n), symmetric=True)
    gamma = cp.Variable(nonneg=True)
    if system.is_discrete:
        constraints = [positive_definite(P), positive_definite(_discrete_brl(system, P, P, gamma))]
    else:
        constraints = [positive_definite(P), negative_definite(_continuous_brl(system, P, None, gamma))]
    report = solve(
        cp.Problem(cp.Minimize(gamma), constraints),
        "bounded-real lemma",
        solver,
        advice="the system is not stable, so its L2 gain is infinite",
    )
    return GainCertificate(gamma=float(gamma.value), report=report)


def gridded_lpv_l2_gain(
    systems: Sequence[StateSpace],
    grid: np.ndarray,
    scheduling: SchedulingRange,
    basis: PolynomialBasis,
    solver: str = DEFAULT_SOLVER,
) -> GainCertificate:
    """Induced L2 gain bound of a continuous-time gridded LPV system with P(rho) = sum f_k(rho) P_k and |rho_dot| <= rate bound.

    systems[g] is the frozen system at grid[g]; the LMI holds at every grid point and both rate extremes.
    """
    n = systems[0].n_states
    P_terms = [cp.Variable((n, n), symmetric=True) for _ in range(basis.degree + 1)]
    gamma = cp.Variable(nonneg=True)
    constraints = []
    for system, rho in zip(systems, grid, strict=True):
        values, slopes = basis.values(rho), basis.derivatives(rho)
        P = sum(v * term for v, term in zip(values, P_terms, strict=True))
        constraints.append(positive_definite(P))
        for rate in scheduling.rate_vertices():
            P_rate = sum(rate * s * term for s, term in zip(slopes, P_terms, strict=True))
            constraints.append(negative_definite(_continuous_brl(system, P, P_rate, gamma)))
    report = solve(
        cp.Problem(cp.Minimize(gamma), constraints),
        "gridded LPV bounded-real lemma",
        solver,
        advice="the LPV system is not stable for all admissible parameter trajectories",
    )
    return GainCertificate(gamma=float(gamma.value), report=report)


def polytopic_lpv_l2_gain(vertex_systems: Sequence[StateSpace], solver: str = DEFAULT_SOLVER) -> GainCertificate:
    """l2 gain bound of a discrete-time polytopic LPV system under arbitrarily fast parameter variation.

    P(theta) is affine on the polytope: the LMI is checked for every pair (vertex now, vertex next),
    which covers the polytope because it is affine in each of theta(k) and theta(k+1) separately.
    """
    n = vertex_systems[0].n_states
    P = [cp.Variable((n, n), symmetric=True) for _ in vertex_systems]
    gamma = cp.Variable(nonneg=True)
    constraints = [positive_definite(p) for p in P]
    for i, system in enumerate(vertex_systems):
        for j in range(len(vertex_systems)):
            constraints.append(positive_definite(symmetric_part(_discrete_brl(system, P[i], P[j], gamma))))
    report = solve(
        cp.Problem(cp.Minimize(gamma), constraints),
        "polytopic LPV bounded-real lemma",
        solver,
        advice="the LPV system is not stable under arbitrary parameter variation",
    )
    return GainCertificate(gamma=float(gamma.value), report=report)
