"""What the drones report over cflib log blocks, as arrays over drones: state, battery, supervisor, variances.

The log callbacks of each drone's cflib thread write one row under a lock; the ground station
reads consistent copies. Downlink loss is counted from the 24-bit millisecond timestamps of the
state block: a gap of k periods means k - 1 packets were lost.
"""

from __future__ import annotations

import threading
import time

import numpy as np

TIMESTAMP_WRAP_MS = 1 << 24
VARIANCE_WINDOW = 10  # samples, as cflib's reset_estimator
VARIANCE_SPREAD = 0.001  # max - min of each variance over the window, as cflib's reset_estimator
SUPERVISOR_FLYING_BIT = 4


class Telemetry:
    """Latest log data of N drones; every array is (N,) or (N, 3), NaN until the first packet."""

    def __init__(self, n_drones: int, state_period_ms: float):
        self.n = n_drones
        self.state_period_ms = state_period_ms
        self.lock = threading.Lock()
        self.position = np.full((n_drones, 3), np.nan)
        self.velocity = np.full((n_drones, 3), np.nan)
        self.battery_v = np.full(n_drones, np.nan)
        self.supervisor_info = np.zeros(n_drones, dtype=np.int64)
        self.received_at = np.full(n_drones, -np.inf)  # monotonic s of the last state packet
        self.state_packets = np.zeros(n_drones, dtype=np.int64)
        self.first_timestamp_ms = np.full(n_drones, -1, dtype=np.int64)
        self.last_timestamp_ms = np.full(n_drones, -1, dtype=np.int64)
        self.elapsed_ms = np.zeros(n_drones, dtype=np.int64)  # unwrapped span between first and last packet
        self.variance = np.full((n_drones, VARIANCE_WINDOW, 3), np.nan)
        self.variance_samples = np.zeros(n_drones, dtype=np.int64)
        self.link_lost = np.zeros(n_drones, dtype=bool)  # set by cflib's connection-lost callback
        self.latency_p95_ms = np.zeros(n_drones)  # cflib's rolling echo p95, pushed on every update

    def record_state(self, drone: int, timestamp_ms: int, position: tuple, velocity: tuple, vbat: float, info: int) -> None:
        """One state log packet of one drone (SI units)."""
        with self.lock:
            self.position[drone] = position
            self.velocity[drone] = velocity
            self.battery_v[drone] = vbat
            self.supervisor_info[drone] = info
            self.received_at[drone] = time.monotonic()
            if self.last_timestamp_ms[drone] >= 0:
                self.elapsed_ms[drone] += (timestamp_ms - self.last_timestamp_ms[drone]) % TIMESTAMP_WRAP_MS
            else:
                self.first_timestamp_ms[drone] = timestamp_ms
            self.last_timestamp_ms[drone] = timestamp_ms
            self.state_packets[drone] += 1

    def record_variance(self, drone: int, variance: tuple) -> None:
        """One Kalman position variance sample (varX, varY, varZ) of one drone."""
        with self.lock:
            self.variance[drone, self.variance_samples[drone] % VARIANCE_WINDOW] = variance
            self.variance_samples[drone] += 1

    def record_lost(self, drone: int) -> None:
        """cflib reported the link of one drone lost."""
        with self.lock:
            self.link_lost[drone] = True

    def record_latency(self, drone: int, latency_p95_ms: float) -> None:
        """cflib's new 95th-percentile echo round trip of one drone."""
        with self.lock:
            self.latency_p95_ms[drone] = latency_p95_ms

    def links(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of (link lost (N,) bool, latency p95 (N,) s)."""
        with self.lock:
            return self.link_lost.copy(), self.latency_p95_ms / 1000.0

    def clear_variance(self) -> None:
        """Forget variance history (after an estimator reset only fresh samples count)."""
        with self.lock:
            self.variance[:] = np.nan
            self.variance_samples[:] = 0

    def converged(self) -> np.ndarray:
        """(N,) True where the last 10 variance samples vary by less than 0.001 on every axis."""
        with self.lock:
            full = self.variance_samples >= VARIANCE_WINDOW
            window = np.where(full[:, None, None], self.variance, 0.0)  # a full window holds no NaN
        spread = window.max(axis=1) - window.min(axis=1)
        return full & np.all(spread < VARIANCE_SPREAD, axis=1)

    def snapshot(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Copies of (position (N,3), velocity (N,3), age s (N,), battery V (N,))."""
        with self.lock:
            age = time.monotonic() - self.received_at
            return self.position.copy(), self.velocity.copy(), age, self.battery_v.copy()

    def flying(self) -> np.ndarray:
        """(N,) supervisor 'flying' bit of the last state packet."""
        with self.lock:
            return ((self.supervisor_info >> SUPERVISOR_FLYING_BIT) & 1).astype(bool)

    def packet_loss(self) -> np.ndarray:
        """(N,) fraction of state packets lost on the downlink since logging started (0 before two packets)."""
        with self.lock:
            expected = np.rint(self.elapsed_ms / self.state_period_ms) + 1.0
            received = self.state_packets.astype(float)
        loss = np.where(received >= 2, 1.0 - received / np.maximum(expected, 1.0), 0.0)
        return np.clip(loss, 0.0, 1.0)
