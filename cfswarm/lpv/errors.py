"""The typed errors of LPV synthesis and analysis, worded for the person running them."""

from __future__ import annotations

import sys


class LmiInfeasibleError(RuntimeError):
    """The LMIs have no solution: no controller (or no certificate) exists for this set-up."""

    def __init__(self, problem: str, status: str, advice: str):
        self.problem = problem
        self.status = status
        super().__init__(f"{problem} is infeasible (solver status {status!r}); {advice}")


class SolverFailedError(RuntimeError):
    """The conic solver stopped without an answer (numerical trouble), which is not a proof of infeasibility."""

    def __init__(self, problem: str, status: str):
        self.problem = problem
        self.status = status
        super().__init__(
            f"{problem}: the solver stopped with status {status!r} and no usable answer; "
            "try a coarser grid or another solver (--solver SCS)"
        )


def report_synthesis_failure(exc: LmiInfeasibleError | SolverFailedError) -> int:
    """Say why a synthesis gave no controller, on stderr; the CLI's exit code: 2 infeasible (the set-up), 3 solver."""
    if isinstance(exc, LmiInfeasibleError):
        print(f"infeasible: {exc}", file=sys.stderr)
        return 2
    print(f"solver failed: {exc}", file=sys.stderr)
    return 3
