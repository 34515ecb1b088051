"""The Loco Positioning System in TDoA3 mode: anchor transmissions and the distance differences N tags measure."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from firmware_params import AnchorLayout
from firmware_params.lps_params import LpsParams, load_lps_params
from sim.jit import borrowed, inlined_kernel, kernel
from sim.kernel_records import borrowed_record
from sim.random_pool import RandomPool, next_normal, next_uniform


UNIFORMS_PER_RECEPTION = 5  # arrival, partner choice, outlier test, size and sign


class LpsConstants(NamedTuple):
    """The TDoA3 schedule and error model (s, m, probabilities), 1.0 when noise is on, and the std the tags attach."""

    period: float
    tx_half_width: float
    packet_loss: float
    white_std: float
    multipath_amplitude: float
    outlier_rate: float
    outlier_min: float
    outlier_max: float
    noise_on: float
    firmware_std: float


class LpsState(NamedTuple):
    """The LPS as the kernel takes it: the anchors' next transmission times (K,), the tags' state (N, K) bool (the
    tag holds anchor k's newest packet; it has ever paired one, so its LOCO2 memory marks the anchor valid), the
    anchors' true positions and those the tags believe (K, 3), the multipath field (wavevectors (3, K * F), phases
    (K * F,)), the constants, the outage windows (W, 2) [start, end) s, and output buffers for the measurements:
    tags (3, M) int64 (drone, partner anchor, sender anchor) and values (2, M) (distance difference m, arrival
    time s)."""

    next_tx: np.ndarray
    heard_latest: np.ndarray
    heard_ever: np.ndarray
    true_anchors: np.ndarray
    known_anchors: np.ndarray
    wavevectors: np.ndarray
    phases: np.ndarray
    k: LpsConstants
    outages: np.ndarray
    tags: np.ndarray
    values: np.ndarray


class LpsConfigError(ValueError):
    """An LPS request that cannot be simulated (unknown anchor, wrong array shape)."""


@dataclass(frozen=True)
class TdoaBatch:
    """TDoA measurements, time-ordered: tag `drone` heard anchor_b's packet and paired it with anchor_a's.

    distance_diff = |p - pos_b| - |p - pos_a| (+ error), in metres, as the firmware's tdoaEngine
    enqueues it; pos_a and pos_b are the anchor positions the tag believes, std the standard
    deviation the tag attaches (the firmware's tdoa3.stddev), time when the packet arrived.
    """

    drone: np.ndarray  # (M,) int
    anchor_a: np.ndarray  # (M,) int, anchor ids
    anchor_b: np.ndarray  # (M,) int, anchor ids
    pos_a: np.ndarray  # (M, 3)
    pos_b: np.ndarray  # (M, 3)
    distance_diff: np.ndarray  # (M,)
    std: np.ndarray  # (M,)
    time: np.ndarray  # (M,)

    @property
    def count(self) -> int:
        """Number of measurements M."""
        return int(self.drone.shape[0])


class Tdoa3Lps:
    """Anchors transmitting at random times and the TDoA measurements every tag forms from them.

    TDoA3 ([LPS] uwb_tdoa_anchor3.c): each anchor transmits at total_rate / (anchors heard + 1),
    clamped to the configured range, every interval randomised. In a room every anchor hears
    all others. A tag that receives anchor B's packet pairs it, as the firmware's tdoaEngine
    does with its default random matching, with a randomly chosen anchor A whose latest
    packet the tag also received, and measures |p - B| - |p - A|.
    """

    def __init__(
        self,
        anchors: AnchorLayout,
        rng: np.random.Generator,
        total_rate_hz: float | None = None,
        std_m: float | None = None,
        outlier_rate: float | None = None,
        noise_on: bool = True,
        params: LpsParams | None = None,
        start_time: float = 0.0,
        pool: RandomPool | None = None,
    ):
        self.params = params if params is not None else load_lps_params()
        p = self.params
        self.anchors = anchors
        self.pool = pool if pool is not None else RandomPool(rng)
        self.noise_on = bool(noise_on)
        self.total_rate_hz = float(total_rate_hz if total_rate_hz is not None else p.total_rate_hz)
        self.std_m = float(std_m if std_m is not None else p.std_m)
        self.firmware_std_m = p.std_m
        self.outlier_rate = float(outlier_rate if outlier_rate is not None else p.outlier_rate)
        if self.total_rate_hz <= 0 or self.std_m < 0 or not 0 <= self.outlier_rate <= 1:
            raise LpsConfigError("LPS needs a positive total rate, a non-negative std and an outlier rate in [0, 1]")
        k = anchors.count
        self.anchor_rate_hz = float(np.clip(self.total_rate_hz / k, p.anchor_rate_min_hz, p.anchor_rate_max_hz))
        self._period = 1.0 / self.anchor_rate_hz
        self.true_anchors = np.array(anchors.positions, dtype=float)  # (K, 3)
        self.known_anchors = np.array(anchors.positions, dtype=float)  # (K, 3) the positions the tags believe
        self.next_tx = start_time + rng.uniform(0.0, self._period, k)  # (K,)
        features = p.multipath_features_per_anchor
        wavevectors = rng.normal(0.0, 1.0 / p.multipath_correlation_length_m, (k, features, 3))  # (K, F, 3)
        phases = rng.uniform(0.0, 2.0 * np.pi, (k, features))  # (K, F)
        self.wavevectors = np.ascontiguousarray(wavevectors.reshape(-1, 3).T, dtype=np.float32)  # (3, K * F)
        self.phases = phases.reshape(-1).astype(np.float32)  # (K * F,)
        self.k = LpsConstants(
            period=float(self._period),
            tx_half_width=float(p.tx_randomisation_s),
            packet_loss=float(p.packet_loss if self.noise_on else 0.0),
            white_std=float(self.std_m * np.sqrt(p.white_variance_share)),
            multipath_amplitude=float(self.std_m * np.sqrt((1.0 - p.white_variance_share) / 2.0) * np.sqrt(2.0 / features)),
            outlier_rate=self.outlier_rate,
            outlier_min=float(p.outlier_min_m),
            outlier_max=float(p.outlier_max_m),
            noise_on=float(self.noise_on),
            firmware_std=float(self.firmware_std_m),
        )
        self.heard_latest: np.ndarray | None = None  # (N, K) bool tag state (LpsState), created by serve
        self.heard_ever: np.ndarray | None = None

    @property
    def known_positions(self) -> np.ndarray:
        """Anchor positions (K, 3) the tags believe, in the layout's anchor order."""
        return self.known_anchors.copy()

    def set_known_positions(self, ids: np.ndarray, positions: np.ndarray) -> None:
        """Make the tags believe anchors `ids` (J,) stand at `positions` (J, 3), as an LPP position packet would."""
        ids = np.atleast_1d(np.asarray(ids, dtype=int))
        positions = np.asarray(positions, dtype=float).reshape(-1, 3)
        if positions.shape[0] != ids.shape[0] or not np.all(np.isfinite(positions)):
            raise LpsConfigError("give one finite [x, y, z] position per anchor id")
        index = self._anchor_index(ids)
        self.known_anchors[index] = positions

    def serve(self, n: int) -> None:
        """Create the tag state (N, K) of n tags on first use; LpsConfigError if it serves another number."""
        if self.heard_latest is None:
            self.heard_latest = np.zeros((n, self.anchors.count), dtype=bool)
            self.heard_ever = np.zeros((n, self.anchors.count), dtype=bool)
        if self.heard_latest.shape[0] != n:
            raise LpsConfigError(
                f"this LPS serves {self.heard_latest.shape[0]} tags; pass positions (N, 3) and outage (N,) for all of them"
            )

    def record(self, n: int, outages: np.ndarray, buffer_size: int) -> LpsState:
        """The kernel's record for n tags (serve), with outage windows (W, 2) and new buffers for buffer_size
        measurements."""
        self.serve(n)
        return LpsState(
            self.next_tx, self.heard_latest, self.heard_ever, self.true_anchors, self.known_anchors, self.wavevectors,
            self.phases, self.k, outages, np.empty((3, buffer_size), dtype=np.int64), np.empty((2, buffer_size)),
        )

    def max_sends(self, window_s: float) -> int:
        """An upper bound on the packets all anchors send in window_s seconds after the previous window."""
        return self.anchors.count * (int(window_s // (self._period - self.params.tx_randomisation_s)) + 2)

    def measure(self, t: float, dt: float, true_positions: np.ndarray, outage: np.ndarray) -> TdoaBatch:
        """Every TDoA measurement the N tags (true_positions (N, 3)) receive during [t, t + dt).

        Tags with outage (N,) True receive nothing. Packets are lost per tag with the configured
        probability; each measurement carries white noise, the multipath error of both anchors
        at the tag's position, and with probability outlier_rate a large extra error. A tag is
        taken at true_positions for the whole window, so keep dt short (one 10 ms estimator period).
        """
        true_positions = np.ascontiguousarray(true_positions, dtype=float)
        n = true_positions.shape[0]
        self.serve(n)
        if true_positions.shape != (n, 3) or np.shape(outage) != (n,):
            raise LpsConfigError(f"this LPS serves {n} tags; pass positions (N, 3) and outage (N,) for all of them")
        until = t + dt
        sends = self.max_sends(max(until - float(self.next_tx.min()), 0.0))
        self.pool.reserve(sends * (1 + UNIFORMS_PER_RECEPTION * n), sends * n)
        lps = self.record(n, np.zeros((0, 2)), sends * n)
        count, _ = measure_tags(until, true_positions, ~np.ascontiguousarray(outage, dtype=bool), lps, self.pool.record, 0, n)
        tags, values = lps.tags, lps.values
        order = np.argsort(values[1, :count], kind="stable")
        drone, a, b = tags[:, :count][:, order]
        known = self.known_anchors
        return TdoaBatch(
            drone=drone,
            anchor_a=self.anchors.ids[a],
            anchor_b=self.anchors.ids[b],
            pos_a=known[a],
            pos_b=known[b],
            distance_diff=values[0, :count][order],
            std=np.full(count, self.firmware_std_m),
            time=values[1, :count][order],
        )

    def _anchor_index(self, ids: np.ndarray) -> np.ndarray:
        """Layout indices of anchor ids; names the first id the layout does not have."""
        matches = ids[:, None] == self.anchors.ids[None, :]
        missing = ~matches.any(axis=1)
        if missing.any():
            raise LpsConfigError(
                f"anchor {ids[missing][0]} is not in the layout {self.anchors.source}; add it to the anchor file"
            )
        return matches.argmax(axis=1)


TWO_PI = 2.0 * math.pi
# Taylor coefficients of sin, y^1 to y^13: on |y| <= pi/2 the remainder is below 1e-9.
S1, S3, S5, S7, S9, S11, S13 = ((-1.0) ** j / math.factorial(2 * j + 1) for j in range(7))


@inlined_kernel
def _cos(phase):
    """cos(phase) to ~1e-9 without a libm call: reduce to [-pi, pi], then 1 - 2 sin^2(r / 2) from its Taylor series."""
    r = phase - TWO_PI * np.floor(phase / TWO_PI + 0.5)
    y = 0.5 * r
    y2 = y * y
    sine = y * (S1 + y2 * (S3 + y2 * (S5 + y2 * (S7 + y2 * (S9 + y2 * (S11 + y2 * S13))))))
    return 1.0 - 2.0 * sine * sine


@inlined_kernel
def _multipath(position, i, features, wavevectors, phases, amplitude, cosines, range_error):
    """Range error (K,) of every anchor at tag i's position (N, 3) into range_error: a random smooth field per anchor.

    A sum of random cosines (random Fourier features of a Gaussian kernel with the configured
    correlation length) whose variance is the multipath share of the error. The phases are
    float32, the firmware's precision (the error, ~1e-6 of the amplitude, is far below anything
    a TDoA measurement resolves); the cosines (scratch (K * F,)) are a polynomial (_cos) that
    the compiler vectorises over all anchors' features at once.
    """
    x, y, z = np.float32(position[i, 0]), np.float32(position[i, 1]), np.float32(position[i, 2])
    for j in range(cosines.shape[0]):
        cosines[j] = x * wavevectors[0, j] + y * wavevectors[1, j] + z * wavevectors[2, j] + phases[j]
    for j in range(cosines.shape[0]):
        cosines[j] = _cos(cosines[j])
    for anchor in range(range_error.shape[0]):
        total = 0.0
        for j in range(anchor * features, (anchor + 1) * features):
            total += cosines[j]
        range_error[anchor] = total * amplitude


@inlined_kernel
def _schedule(until, next_tx, k, uniform, cursor):
    """Packets sent before `until`, in time order: (times (E,), anchor indices (E,)); advances next_tx (K,).

    Each anchor sends at next_tx and then every period plus a uniform jitter of +-tx_randomisation.
    """
    period, half_width = k.period, k.tx_half_width
    earliest = until
    for anchor in range(next_tx.shape[0]):
        earliest = min(earliest, next_tx[anchor])
    rounds = int((until - earliest) // (period - half_width)) + 2
    times = np.empty(rounds * next_tx.shape[0])
    anchors = np.empty(rounds * next_tx.shape[0], dtype=np.int64)
    count = 0
    for anchor in range(next_tx.shape[0]):
        while next_tx[anchor] < until:
            times[count] = next_tx[anchor]
            anchors[count] = anchor
            count += 1
            next_tx[anchor] += period + (2.0 * next_uniform(uniform, cursor) - 1.0) * half_width
    for e in range(1, count):  # insertion sort by time, stable: few packets per window
        time, anchor = times[e], anchors[e]
        j = e
        while j > 0 and times[j - 1] > time:
            times[j], anchors[j] = times[j - 1], anchors[j - 1]
            j -= 1
        times[j], anchors[j] = time, anchor
    return times[:count], anchors[:count]


@kernel
def measure_tags(until, positions, listening, lps, pool, lo, hi):
    """The TDoA measurements drones lo..hi-1 take of all packets sent before `until` (Tdoa3Lps.measure): returns
    their number M and the number all N drones take.

    Writes lps.tags (3, >= M) = (drone, partner anchor a, sender anchor b) and lps.values (2, >= M) =
    (distance difference, arrival time), drone by drone and each drone's in time order. A tag
    listening (N,) receives a packet unless lost; it pairs it with one of the other anchors
    whose latest packet it holds (lps.heard_latest and heard_ever updated), picked uniformly (the firmware's
    default random matching). Random numbers come from the pool (uniform, normal, cursor).
    Which packets a tag receives and pairs, and so how many numbers it draws, does not depend on
    its position: every drone's draws and tag state are run, the geometry only for lo..hi-1,
    so each drone gets the same numbers however the swarm is split.
    """
    positions, listening, lps, pool = borrowed(positions), borrowed(listening), borrowed_record(lps), borrowed_record(pool)
    next_tx, heard_latest, heard_ever, truth, _, wavevectors, phases, k, _, tags, values = lps
    uniform, normal, cursor = pool
    n, n_anchors = positions.shape[0], next_tx.shape[0]
    features = phases.shape[0] // n_anchors
    noise_on = k.noise_on != 0.0
    loss, outlier_rate = k.packet_loss, k.outlier_rate
    times, senders = _schedule(until, next_tx, k, uniform, cursor)
    if times.shape[0] * n > tags.shape[1]:
        raise ValueError("TDoA output buffers too small for this window")
    range_error = np.zeros(n_anchors)
    cosines = np.empty(phases.shape[0])
    count = 0
    total = 0
    for i in range(n):
        own = lo <= i < hi
        if own and noise_on and listening[i] and times.shape[0] > 0:
            _multipath(positions, i, features, wavevectors, phases, k.multipath_amplitude, cosines, range_error)
        for e in range(times.shape[0]):
            sender = senders[e]
            received = listening[i]
            if received and loss > 0.0:
                received = next_uniform(uniform, cursor) >= loss
            if received:
                held = 0
                for a in range(n_anchors):
                    if a != sender and heard_latest[i, a]:
                        held += 1
                if held > 0:
                    pick = min(int(next_uniform(uniform, cursor) * held), held - 1)
                    partner = 0
                    for a in range(n_anchors):
                        if a != sender and heard_latest[i, a]:
                            if pick == 0:
                                partner = a
                                break
                            pick -= 1
                    white, outlier, is_outlier = 0.0, 0.0, False
                    if noise_on:
                        white = next_normal(normal, cursor)
                        if outlier_rate > 0.0 and next_uniform(uniform, cursor) < outlier_rate:
                            size = k.outlier_min + (k.outlier_max - k.outlier_min) * next_uniform(uniform, cursor)
                            outlier = size if next_uniform(uniform, cursor) >= 0.5 else -size
                            is_outlier = True
                    if own:
                        to_a = 0.0
                        to_b = 0.0
                        for axis in range(3):
                            da = positions[i, axis] - truth[partner, axis]
                            db = positions[i, axis] - truth[sender, axis]
                            to_a += da * da
                            to_b += db * db
                        to_a, to_b = np.sqrt(to_a), np.sqrt(to_b)
                        difference = to_b - to_a
                        if noise_on:
                            difference = (to_b + range_error[sender]) - (to_a + range_error[partner]) + k.white_std * white
                            if is_outlier:
                                difference += outlier
                        tags[0, count], tags[1, count], tags[2, count] = i, partner, sender
                        values[0, count], values[1, count] = difference, times[e]
                        count += 1
                    total += 1
                    heard_ever[i, sender] = True
            heard_latest[i, sender] = received
    return count, total
