"""Benchmark the gridded LPV synthesis (Theorem 2.1): time on the default grid and its growth with the grid size.

For grids of 2, 3, 5, 7 and 9 points over v_t (the default grid is 5) it times the whole
continuous-time unicycle synthesis (least gamma, then the backed-off controller solve) and
prints each time as a ratio to the smallest grid measured in the same run, with the number of
LMIs and gamma; the polytopic discrete-time synthesis (Algorithm 1) is timed once beside it.

    python scripts/bench_lpv.py [--grids 2 3 5 7 9] [--repeat 1]
"""

from __future__ import annotations

import argparse
import time
import warnings

from cfswarm.lpv.parameters import load_unicycle_design
from cfswarm.lpv.unicycle_design import scheduling_range, synthesize_continuous, synthesize_discrete


def timed(function, repeat: int) -> tuple[float, object]:
    """Best wall time of `repeat` calls and the last result."""
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[2, 3, 5, 7, 9])
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    warnings.filterwarnings("ignore", message="Solution may be inaccurate")
    design = load_unicycle_design()
    rates = scheduling_range(design).rate_vertices().size
    print(f"continuous-time gridded synthesis, default grid {design.grid_points} points, rate vertices {rates}")
    print(f"{'grid':>5} {'LMIs':>5} {'time s':>8} {'ratio':>7} {'gamma':>8}")
    baseline = None
    for points in sorted(args.grids):
        seconds, result = timed(lambda points=points: synthesize_continuous(design, grid_points=points), args.repeat)
        baseline = baseline or seconds
        marker = "  <- default" if points == design.grid_points else ""
        print(f"{points:>5} {points * (rates + 1):>5} {seconds:>8.2f} {seconds / baseline:>7.2f} {result.gamma:>8.4f}{marker}")
    seconds, result = timed(lambda: synthesize_discrete(design), args.repeat)
    print(f"discrete-time polytopic synthesis (2 vertices, 4 vertex pairs): {seconds:.2f} s, "
          f"ratio {seconds / baseline:.2f} to the {min(args.grids)}-point grid, gamma {result.gamma:.4f}")


if __name__ == "__main__":
    main()
