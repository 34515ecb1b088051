"""Small helpers around cvxpy for the LMIs: symmetric blocks, strict inequalities with a margin, solving with a clear verdict."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from cfswarm.lpv.errors import LmiInfeasibleError, SolverFailedError

# Strict LMIs F > 0 are imposed as F >= STRICTNESS * I; SDP solvers only handle non-strict ones.
STRICTNESS = 1e-7
DEFAULT_SOLVER = "CLARABEL"


@dataclass(frozen=True)
class SolveReport:
    """What the solver said: its name, status string and the optimal value (None when infeasible)."""

    solver: str
    status: str
    value: float | None


def symmetric_part(block: cp.Expression) -> cp.Expression:
    """(M + M^T)/2, so cvxpy sees an expression it can prove symmetric."""
    return 0.5 * (block + block.T)


def positive_definite(expression: cp.Expression, margin: float = STRICTNESS) -> cp.Constraint:
    """expression > 0, imposed as expression >= margin I on its symmetric part."""
    n = expression.shape[0]
    return symmetric_part(expression) >> margin * np.eye(n)


def negative_definite(expression: cp.Expression, margin: float = STRICTNESS) -> cp.Constraint:
    """expression < 0, imposed as expression <= -margin I on its symmetric part."""
    n = expression.shape[0]
    return symmetric_part(expression) << -margin * np.eye(n)


def solve(problem: cp.Problem, name: str, solver: str = DEFAULT_SOLVER, advice: str = "") -> SolveReport:
    """Solve an LMI problem; raise LmiInfeasibleError on a proof of infeasibility, SolverFailedError on numerical failure.

    An 'optimal_inaccurate' answer is accepted (and reported as such) because the LMIs are
    checked again by the callers on the constructed controller; cvxpy's own warning about it is
    silenced, since the status in the report says the same where the caller can word it.
    """
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
            problem.solve(solver=solver)
    except cp.error.SolverError as exc:
        raise SolverFailedError(name, f"solver error: {exc}") from None
    status = str(problem.status)
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
        raise LmiInfeasibleError(name, status, advice or "relax the specification or widen the weights")
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverFailedError(name, status)
    return SolveReport(solver=solver, status=status, value=None if problem.value is None else float(problem.value))
