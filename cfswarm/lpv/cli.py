"""Command-line entry `cfswarm lpv synthesize`, registered on the main parser's subparsers.

`cfswarm certify` needs missions and the simulator, so it lives outside the library: cfswarm.certify_cli.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from cfswarm.lpv.errors import LmiInfeasibleError, SolverFailedError, report_synthesis_failure

FORMATION_EXAMPLES = ("iff", "coupled")
EXAMPLES = ("unicycle-ct", "unicycle-dt") + FORMATION_EXAMPLES + ("auv",)


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `lpv synthesize --example unicycle-ct|unicycle-dt [--grid N] [--solver S] [--design FILE]`."""
    lpv = subparsers.add_parser("lpv", help="LPV controller synthesis for the agents' tracking loops")
    commands = lpv.add_subparsers(dest="lpv_command", required=True)
    synth = commands.add_parser("synthesize", help="synthesise a thesis example and print its gamma")
    synth.add_argument("--example", choices=EXAMPLES, required=True, help="unicycle-ct: (3.10)+(3.12); unicycle-dt: (3.11)+(4.23); "
        "iff: the information flow filter (4.21); coupled: the coupled formation controller (4.24); "
        "auv: the Hippocampus AUV's cascaded inner/outer loops (3.14)-(3.17)")
    synth.add_argument("--grid", type=int, default=None, help="grid points over v_t (unicycle-ct; default from the design file)")
    synth.add_argument(
        "--x-degree", type=int, default=None,
        help="degree of X(rho) (unicycle-ct; default from the design file: 0, a controller without rate measurement)",
    )
    synth.add_argument(
        "--y-degree", type=int, default=None, help="degree of Y(rho) (unicycle-ct; default from the design file)"
    )
    synth.add_argument("--solver", default=None, help="cvxpy solver (default CLARABEL; or SCS)")
    synth.add_argument("--design", default=None, help="design file (default firmware_params/lpv/unicycle.yaml, auv.yaml for auv)")
    synth.add_argument(
        "--write-cache",
        action="store_true",
        help="store the unicycle-ct (or auv) controller as the SIL's cache in firmware_params/lpv/",
    )
    synth.set_defaults(func=run_synthesize)
    return synth


def run_synthesize(args: argparse.Namespace) -> int:
    """Run one example synthesis; print gamma, the thesis value and the solver status.

    Exit codes: 0 solved, 2 infeasible (no controller meets the weights) or bad arguments, 3 solver failure.
    """
    from cfswarm.lpv.lmi import DEFAULT_SOLVER
    from cfswarm.lpv.parameters import load_unicycle_design
    from cfswarm.lpv.unicycle_design import synthesize_continuous, synthesize_discrete

    if args.example in FORMATION_EXAMPLES:
        from cfswarm.lpv.formation_cli import run_formation_example

        return run_formation_example(args)
    if args.example == "auv":
        from cfswarm.lpv.auv_cli import run_auv_example

        return run_auv_example(args)
    solver = args.solver or DEFAULT_SOLVER
    if args.grid is not None and args.example != "unicycle-ct":
        print("--grid sets the unicycle-ct grid over v_t; the unicycle-dt design is polytopic: drop --grid", file=sys.stderr)
        return 2
    if args.grid is not None and args.grid < 2:
        print(f"--grid must be at least 2 points over v_t (its two ends), got {args.grid}", file=sys.stderr)
        return 2

    design = load_unicycle_design(args.design)
    for name in ("x_degree", "y_degree"):
        degree = getattr(args, name)
        if degree is not None and degree < 0:
            print(f"--{name.replace('_', '-')} must be >= 0", file=sys.stderr)
            return 2
    design = dataclasses.replace(
        design,
        x_basis_degree=design.x_basis_degree if args.x_degree is None else args.x_degree,
        y_basis_degree=design.y_basis_degree if args.y_degree is None else args.y_degree,
    )
    if args.write_cache and (args.x_degree is not None or args.y_degree is not None):
        print("--write-cache stores the design file's own controller; drop --x-degree/--y-degree", file=sys.stderr)
        return 2
    if args.write_cache and (args.example != "unicycle-ct" or args.grid is not None):
        print("--write-cache stores the unicycle-ct controller on the design file's own grid; drop --grid", file=sys.stderr)
        return 2
    try:
        if args.example == "unicycle-ct":
            result = synthesize_continuous(design, grid_points=args.grid, solver=solver)
            thesis, status = design.ct_thesis_gamma, result.optimal_report.status
            if args.write_cache:
                from cfswarm.lpv.controller_cache import store_controller
                from cfswarm.lpv.parameters import DEFAULT_UNICYCLE_FILE

                store_controller(result.controller, args.design or DEFAULT_UNICYCLE_FILE)
        else:
            result = synthesize_discrete(design, solver=solver)
            thesis, status = design.dt_thesis_gamma, result.report.status
    except (LmiInfeasibleError, SolverFailedError) as exc:
        return report_synthesis_failure(exc)
    print(f"gamma = {result.gamma:.4f}  (thesis {thesis:.4f})  solver {solver}: {status}")
    if args.example == "unicycle-ct" and result.controller.needs_rate:
        print("the controller needs a measurement of d v_t/dt (X depends on v_t), so the SIL cannot fly it")
    return 0
