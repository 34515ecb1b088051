"""`cfswarm lpv synthesize --example iff|coupled`: chapter 4's two syntheses, their gammas beside the thesis's."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from cfswarm.lpv.errors import LmiInfeasibleError, SolverFailedError, report_synthesis_failure
from cfswarm.lpv.parameters import FirstOrderWeight
from cfswarm.lpv.state_space import StateSpace


def siso_polynomials(system: StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """(numerator, denominator) coefficients in z^-1, denominator monic, of a SISO discrete system.

    C (zI - A)^-1 B = (det(zI - A + B C) - det(zI - A)) / det(zI - A).
    """
    denominator = np.poly(system.A)
    numerator = system.D[0, 0] * denominator + np.poly(system.A - system.B @ system.C) - denominator
    return numerator, denominator


def polynomial_text(coefficients: np.ndarray) -> str:
    """'c0 + c1 z^-1 + ...' with four significant digits."""
    terms = []
    for k, c in enumerate(coefficients):
        power = "" if k == 0 else (" z^-1" if k == 1 else f" z^-{k}")
        terms.append(f"{c:.4g}{power}")
    return " + ".join(terms).replace("+ -", "- ")


def weight_text(weight: FirstOrderWeight) -> str:
    """A first-order weight as '(b0 + b1 z^-1) / (1 + a1 z^-1)'."""
    return f"({polynomial_text(np.array(weight.numerator))}) / ({polynomial_text(np.array(weight.denominator))})"


def run_formation_example(args: argparse.Namespace) -> int:
    """Run the iff or coupled synthesis; exit 0 solved, 2 bad input or infeasible, 3 solver failure."""
    from cfswarm.lpv.formation_cache import coupled_cache_file, store_coupled
    from cfswarm.lpv.formation_design import (ABSOLUTE, TRACKING, frozen_peak_gain, load_formation_design, synthesize_coupled,
                                              synthesize_filter)
    from cfswarm.lpv.lmi import DEFAULT_SOLVER
    from firmware_params import ConfigError

    for flag, value in (("--grid", args.grid), ("--x-degree", args.x_degree), ("--y-degree", args.y_degree)):
        if value is not None:
            print(f"{flag} sets the unicycle-ct design; the {args.example} design is polytopic: drop {flag}", file=sys.stderr)
            return 2
    if args.write_cache and args.example == "iff":
        print("--write-cache stores a controller (unicycle-ct or coupled); the filter needs none: drop it", file=sys.stderr)
        return 2
    solver = args.solver or DEFAULT_SOLVER
    try:
        design = load_formation_design(unicycle_file=args.design)
        if args.example == "iff":
            result = synthesize_filter(design, solver)
            numerator, denominator = siso_polynomials(result.filter)
            print(f"gamma = {result.gamma:.4f}  (thesis {design.iff_thesis_gamma:.4f})  solver {solver}: {result.report.status}")
            print(f"F = ({polynomial_text(numerator)}) / ({polynomial_text(denominator)}) I_2")
            print(f"    thesis (4.22): {weight_text(design.iff_thesis_filter)} I_2")
        else:
            result = synthesize_coupled(design, solver)
            if args.write_cache:
                store_coupled(result, design, coupled_cache_file(ABSOLUTE))
            modes = design.graph.modes()
            print(f"gamma = {result.gamma:.4f}  (thesis {design.coupled_thesis_gamma:.2f})  solver {solver}: {result.report.status}")
            print(
                f"certified at lambda_N = {modes.lambda_max():.4f} (thesis {design.thesis_lambda_max}); "
                f"lambda_2 = {modes.lambda_2():.4f} (thesis {design.thesis_lambda_2}), kappa(Z) = {modes.condition_number:.3f}"
            )
            worst = frozen_peak_gain(design, result)
            print(f"frozen modal loops at every follower eigenvalue, v_t in [-1, 1]: stable, peak gain {worst:.4f}")
            flown = synthesize_coupled(design, solver, TRACKING)
            if args.write_cache:
                store_coupled(flown, design, coupled_cache_file(TRACKING))
            print(f"flown, v_t turning the tracking error instead of the position: gamma = {flown.gamma:.4f}  solver {solver}: "
                  f"{flown.report.status}; frozen modal loops stable, peak gain {frozen_peak_gain(design, flown):.4f}")
    except ConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    except (LmiInfeasibleError, SolverFailedError) as exc:
        return report_synthesis_failure(exc)
    except ValueError as exc:
        print(f"no usable controller: {exc}", file=sys.stderr)
        return 3
    return 0
