"""`cfswarm certify --mission FILE [--gamma G] [--seed N]`: print a mission's Theorem 5.1 certificate.

Registered on the main parser; cvxpy and the simulator load only when the command runs
(cfswarm.flocking_certificate), so `cfswarm --help` stays fast.
"""

from __future__ import annotations

import argparse
import math
import sys


def add_certify_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `certify --mission FILE [--gamma G] [--seed N]`: Theorem 5.1's damping condition for a mission."""
    certify_command = subparsers.add_parser("certify", help="check Theorem 5.1's damping condition for a mission")
    certify_command.add_argument("--mission", required=True, help="mission TOML file or built-in name")
    certify_command.add_argument(
        "--gamma", type=float, default=None, help="use this tracking-loop L2 gain instead of identifying it from the SIL"
    )
    certify_command.add_argument("--seed", type=int, default=1, help="seed of the identification run")
    certify_command.add_argument("--solver", default=None, help="cvxpy solver (default CLARABEL; or SCS)")
    certify_command.set_defaults(func=run_certify)
    return certify_command


def run_certify(args: argparse.Namespace) -> int:
    """Print the Theorem 5.1 certificate of a mission; exit 0 if it holds, 1 if not, 2 bad mission, 3 no certificate."""
    from cfswarm.flocking_certificate import certify
    from cfswarm.mission import load_mission
    from cfswarm.lpv.certificate import IdentificationError
    from cfswarm.lpv.errors import LmiInfeasibleError, SolverFailedError
    from cfswarm.lpv.lmi import DEFAULT_SOLVER
    from firmware_params import ConfigError

    if args.gamma is not None and not (math.isfinite(args.gamma) and args.gamma > 0):
        print(f"--gamma must be a positive, finite L2 gain of the tracking loop, got {args.gamma}", file=sys.stderr)
        return 2
    if args.seed < 0:
        print(f"--seed must be a non-negative integer, got {args.seed}", file=sys.stderr)
        return 2
    try:
        mission = load_mission(args.mission)
        certificate = certify(mission, gamma=args.gamma, seed=args.seed, solver=args.solver or DEFAULT_SOLVER)
    except ConfigError as exc:
        print(f"bad mission: {exc}", file=sys.stderr)
        return 2
    except (LmiInfeasibleError, SolverFailedError, IdentificationError) as exc:
        print(f"cannot certify: {exc}", file=sys.stderr)
        return 3
    print(certificate.summary())
    if mission.flocking.coupling == "virtual":
        print("flocking.coupling = 'virtual': the filter flocks on its own (q, p), so the tracking error does not feed "
              "back into it; Theorem 5.1 bounds the measured coupling of (5.27), which this mission does not fly")
    return 0 if certificate.holds else 1
