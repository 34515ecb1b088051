"""Hover estimate-error statistics of the simulated LPS + IMU + onboard Kalman filter.

Hovering drones at a few places in the arena (centre, edge, corner, low, high) run the
firmware's EKF on TDoA3 measurements and a noisy IMU; after a settling time the script prints,
per place and over all, the RMS of the horizontal error, the RMS of the vertical error and the
95th percentile of the 3-D error. Several seeds give several multipath environments.

    python scripts/lps_stats.py [--anchors FILE] [--seeds 4] [--duration 40] [--settle 5]
"""

from __future__ import annotations

import argparse

import numpy as np

from firmware_params import load_anchors
from sim.control_stack.estimator import KalmanEstimator
from sim.imu import Imu
from sim.lps import Tdoa3Lps

PLACES = {
    "centre": (2.0, 1.5, 1.0),
    "edge": (2.0, 0.25, 1.0),
    "corner": (0.3, 0.3, 1.0),
    "low": (2.0, 1.5, 0.3),
    "high": (2.0, 1.5, 2.0),
}
PREDICT_DT = 0.01


def hover_errors(anchor_file: str | None, seed: int, duration_s: float, settle_s: float) -> np.ndarray:
    """Estimate errors (T, P, 3) of drones hovering at PLACES after settle_s, for one seed."""
    rng = np.random.default_rng(seed)
    truth = np.array(list(PLACES.values()))  # (P, 3)
    n = truth.shape[0]
    lps = Tdoa3Lps(load_anchors(anchor_file), rng)
    imu = Imu(n, rng)
    start = truth + rng.normal(0.0, 0.3, truth.shape)
    estimator = KalmanEstimator(n, start)
    hover_force = np.tile([0.0, 0.0, estimator.params.gravity_m_s2], (n, 1))
    still = np.zeros((n, 3))
    flying = np.ones(n, dtype=bool)
    no_outage = np.zeros(n, dtype=bool)
    errors = []
    steps = int(round(duration_s / PREDICT_DT))
    for step in range(steps):
        t = step * PREDICT_DT
        acc, gyro = imu.sample(hover_force, still, PREDICT_DT)
        estimator.predict(PREDICT_DT, acc, gyro, flying)
        estimator.update_tdoa(lps.measure(t, PREDICT_DT, truth, no_outage))
        if t >= settle_s:
            errors.append(estimator.position - truth)
    return np.array(errors)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--anchors", default=None, help="anchor file (default firmware_params/anchors/arena.yaml)")
    parser.add_argument("--seeds", type=int, default=4, help="number of multipath environments (seeds 0..N-1)")
    parser.add_argument("--duration", type=float, default=40.0, help="simulated seconds per seed")
    parser.add_argument("--settle", type=float, default=5.0, help="seconds ignored while the filter converges")
    args = parser.parse_args()
    errors = np.concatenate([hover_errors(args.anchors, seed, args.duration, args.settle) for seed in range(args.seeds)])
    print(f"hover estimate error, {args.seeds} seeds x {args.duration - args.settle:.0f} s after {args.settle:.0f} s settling")
    print(f"{'place':8s} {'position':>18s} {'RMS xy [m]':>11s} {'RMS z [m]':>10s} {'p95 3-D [m]':>12s}")
    for index, (name, place) in enumerate(PLACES.items()):
        print(_row(name, f"{place}", errors[:, index]))
    print(_row("all", "", errors.reshape(-1, 3)))


def _row(name: str, place: str, errors: np.ndarray) -> str:
    """One table line for errors (T, 3)."""
    rms_xy = np.sqrt((errors[:, :2] ** 2).sum(axis=1).mean())
    rms_z = np.sqrt((errors[:, 2] ** 2).mean())
    p95 = np.percentile(np.linalg.norm(errors, axis=1), 95)
    return f"{name:8s} {place:>18s} {rms_xy:11.3f} {rms_z:10.3f} {p95:12.3f}"


if __name__ == "__main__":
    main()
