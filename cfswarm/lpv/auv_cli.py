"""`cfswarm lpv synthesize --example auv`: the AUV's cascaded LPV design (section 3.2.2), its gammas beside the thesis's."""

from __future__ import annotations

import argparse
import sys

from cfswarm.lpv.errors import LmiInfeasibleError, SolverFailedError, report_synthesis_failure


def run_auv_example(args: argparse.Namespace) -> int:
    """Synthesise the inner and outer loops; print each gamma and bandwidth target; exit 0 solved, 2 bad input or infeasible, 3 solver failure."""
    from cfswarm.lpv.auv_cache import store_cascade
    from cfswarm.lpv.auv_design import synthesize_cascade
    from cfswarm.lpv.auv_parameters import DEFAULT_AUV_FILE, load_auv_design
    from cfswarm.lpv.lmi import DEFAULT_SOLVER
    from firmware_params import ConfigError

    for option in ("grid", "x_degree", "y_degree"):
        if getattr(args, option) is not None:
            print(f"--{option.replace('_', '-')} is for unicycle-ct; the AUV's grids are in its design file", file=sys.stderr)
            return 2
    solver = args.solver or DEFAULT_SOLVER
    try:
        design = load_auv_design(args.design)
    except ConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    try:
        cascade = synthesize_cascade(design, solver)
    except (LmiInfeasibleError, SolverFailedError) as exc:
        return report_synthesis_failure(exc)
    for name, loop, thesis in (("inner", cascade.inner, design.inner), ("outer", cascade.outer, design.outer)):
        points = loop.controller.A.shape[0]
        print(f"{name} gamma = {loop.gamma:.4f}  (thesis {thesis.thesis_gamma:.4f})  its controller certified at "
              f"{loop.controller.gamma:.4f} on {points} grid points  solver {solver}: {loop.optimal_report.status}, "
              f"construction {loop.controller_report.status}")
    if args.write_cache:
        store_cascade(cascade.inner.controller, cascade.outer.controller, args.design or DEFAULT_AUV_FILE)
        print("cached in firmware_params/lpv/auv_controller.npz")
    return 0
