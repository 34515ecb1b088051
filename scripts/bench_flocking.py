"""Benchmark: one flocking-filter step for N = 3 ... 10000 agents, against a per-agent-loop implementation.

Prints the time of FlockingFilter.step (arrays over agents, with its compiled per-pair kernels),
the per-agent-loop time measured in the same run (N <= 1000; beyond that the loop takes
minutes), their ratio, and the scaling time(10000) / time(1000).
Targets (issue 2): >= 50x at N = 1000; time(10000) / time(1000) <= 15.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cfswarm.fields import QuadraticField, ScalarField
from cfswarm.flocking import PairPotential
from cfswarm.flocking_filter import FlockingFilter, FlockingParams
from cfswarm.navigation import SOURCE_SEEKING, MissionLaw
from cfswarm.swarm_state import SwarmState

D = 0.6


def scenario(n: int, rng: np.random.Generator):
    """N agents on a jittered grid at spacing d (about 4-8 neighbours each), on a wide quadratic field."""
    side = int(np.ceil(np.sqrt(n)))
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:n] * D
    positions = np.column_stack([grid + rng.normal(0, 0.05, (n, 2)), np.full(n, 0.5)])
    velocities = np.column_stack([rng.normal(0, 0.1, (n, 2)), np.zeros(n)])
    field = ScalarField(QuadraticField(np.array([side * D / 2, side * D / 3]), np.array([1.0, 2.0])))
    psi = field.value(positions)
    state = SwarmState(0.0, positions, velocities, np.ones(n, dtype=bool), psi)
    params = FlockingParams(PairPotential(D, 1.2 * D, 0.1, 0.2, 10.0, 10.0), c=1.5, c1=0.3, c2=1.0,
                            comm_range=2.0 * D, dimension=2, gradient="estimated", hessian="estimated",
                            navigation="per_agent", max_speed=0.5)
    law = MissionLaw(SOURCE_SEEKING, mu=0.5, beta=1.5)
    return state, params, law, field


def loop_step(state: SwarmState, params: FlockingParams, law: MissionLaw, q: np.ndarray, p: np.ndarray, dt: float):
    """The same step written agent by agent, neighbour by neighbour: the baseline."""
    pot = params.potential
    x, v, psi = state.positions[:, :2], state.velocities[:, :2], state.psi
    n = x.shape[0]
    u = np.zeros((n, 2))
    for i in range(n):
        rows, deltas = [], []
        for j in range(n):
            if i == j:
                continue
            z = x[j] - x[i]
            dist = float(np.hypot(z[0], z[1]))
            if dist <= pot.r:
                force = pot.force(z[None])[0]
                weight = pot.adjacency(z[None])[0]
                u[i] += force + weight * (v[j] - v[i])
            if dist <= params.comm_range:
                rows.append([z[0], z[1], 0.5 * z[0] ** 2, z[0] * z[1], 0.5 * z[1] ** 2])
                deltas.append(psi[j] - psi[i])
        gradient, hessian = np.zeros(2), np.eye(2)
        if len(rows) >= 5:
            theta, *_ = np.linalg.lstsq(np.array(rows), np.array(deltas), rcond=None)
            gradient = theta[:2]
            hessian = np.array([[theta[2], theta[3]], [theta[3], theta[4]]])
        u[i] += -params.c * v[i] - law.mu * gradient - law.beta * hessian @ v[i]
        p[i] += dt * u[i]
        speed = np.linalg.norm(p[i])
        if speed > params.max_speed:
            p[i] *= params.max_speed / speed
        q[i] += dt * p[i]
    return q, p


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="3,100,1000,10000")
    parser.add_argument("--loop-limit", type=int, default=1000, help="largest N the per-agent loop is timed at")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    vector_times = {}
    print(f"{'N':>6} {'filter step':>12} {'per-agent loop':>15} {'ratio':>8}")
    for n in [int(s) for s in args.sizes.split(",")]:
        state, params, law, field = scenario(n, rng)
        filt = FlockingFilter(params, law, field, 0.5)
        filt.reset(state)
        repeats = 20 if n <= 1000 else 5
        vector_times[n] = best_of(lambda: filt.step(0.02, state), repeats)
        loop_text, ratio_text = "-", "-"
        if n <= args.loop_limit:
            q, p = state.positions[:, :2].copy(), state.velocities[:, :2].copy()
            loop_time = best_of(lambda: loop_step(state, params, law, q, p, 0.02), 1 if n >= 1000 else 3)
            loop_text, ratio_text = f"{loop_time * 1e3:12.2f} ms", f"{loop_time / vector_times[n]:7.0f}x"
        print(f"{n:>6} {vector_times[n] * 1e3:9.3f} ms {loop_text:>15} {ratio_text:>8}")
    if 1000 in vector_times and 10000 in vector_times:
        print(f"scaling time(10000) / time(1000) = {vector_times[10000] / vector_times[1000]:.1f} (target <= 15)")


if __name__ == "__main__":
    main()
