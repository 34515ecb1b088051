"""The Loco Positioning System in TDoA3 mode: anchor transmissions and the distance differences N tags measure."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from firmware_params import AnchorLayout
from firmware_params.lps_params import LpsParams, load_lps_params
from sim.compiled import kernel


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
    ):
        self.params = params if params is not None else load_lps_params()
        p = self.params
        self.anchors = anchors
        self.rng = rng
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
        self._true_positions = np.array(anchors.positions, dtype=float)  # (K, 3)
        self._known_positions = self._true_positions.copy()  # (K, 3), what the tags believe
        self._next_tx = start_time + rng.uniform(0.0, self._period, k)  # (K,)
        self._white_std = self.std_m * np.sqrt(p.white_variance_share)
        features = p.multipath_features_per_anchor
        self._multipath_amplitude = self.std_m * np.sqrt((1.0 - p.white_variance_share) / 2.0) * np.sqrt(2.0 / features)
        self._wavevectors = rng.normal(0.0, 1.0 / p.multipath_correlation_length_m, (k, features, 3))  # (K, F, 3)
        self._phases = rng.uniform(0.0, 2.0 * np.pi, (k, features))  # (K, F)
        self._wavevectors_flat = self._wavevectors.reshape(-1, 3).T.astype(np.float32)  # (3, K * F)
        self._phases_flat = self._phases.reshape(-1).astype(np.float32)  # (K * F,)
        self._heard_latest: np.ndarray | None = None  # (N, K) bool: tag holds anchor k's newest packet

    @property
    def known_positions(self) -> np.ndarray:
        """Anchor positions (K, 3) the tags believe, in the layout's anchor order."""
        return self._known_positions.copy()

    def set_known_positions(self, ids: np.ndarray, positions: np.ndarray) -> None:
        """Make the tags believe anchors `ids` (J,) stand at `positions` (J, 3), as an LPP position packet would."""
        ids = np.atleast_1d(np.asarray(ids, dtype=int))
        positions = np.asarray(positions, dtype=float).reshape(-1, 3)
        if positions.shape[0] != ids.shape[0] or not np.all(np.isfinite(positions)):
            raise LpsConfigError("give one finite [x, y, z] position per anchor id")
        index = self._anchor_index(ids)
        self._known_positions[index] = positions

    def measure(self, t: float, dt: float, true_positions: np.ndarray, outage: np.ndarray) -> TdoaBatch:
        """Every TDoA measurement the N tags (true_positions (N, 3)) receive during [t, t + dt).

        Tags with outage (N,) True receive nothing. Packets are lost per tag with the configured
        probability; each measurement carries white noise, the multipath error of both anchors
        at the tag's position, and with probability outlier_rate a large extra error. A tag is
        taken at true_positions for the whole window, so keep dt short (one 10 ms estimator period).
        """
        true_positions = np.ascontiguousarray(true_positions, dtype=float)
        n = true_positions.shape[0]
        if self._heard_latest is None:
            self._heard_latest = np.zeros((n, self.anchors.count), dtype=bool)
        if self._heard_latest.shape[0] != n or true_positions.shape != (n, 3) or np.shape(outage) != (n,):
            raise LpsConfigError(f"this LPS serves {self._heard_latest.shape[0]} tags; pass positions (N, 3) and outage (N,) for all of them")
        tx_times, tx_anchors = self._transmissions(t + dt)
        drone, a, b, times = self._pairings(tx_times, tx_anchors, ~np.ascontiguousarray(outage, dtype=bool))
        distance_diff = self._distance_differences(true_positions, drone, a, b)
        return TdoaBatch(
            drone=drone,
            anchor_a=self.anchors.ids[a],
            anchor_b=self.anchors.ids[b],
            pos_a=self._known_positions[a],
            pos_b=self._known_positions[b],
            distance_diff=distance_diff,
            std=np.full(drone.size, self.firmware_std_m),
            time=times,
        )

    def _pairings(
        self, tx_times: np.ndarray, tx_anchors: np.ndarray, listening: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Which tag pairs which anchors for packets (E,) sent by tx_anchors at tx_times: (drone, a, b, time), each (M,).

        A tag that receives anchor b's packet pairs it with a random anchor a != b whose latest
        packet it also received (the firmware checks the sequence number anchor b reports for a
        against the one it stored); see _pair_packets.
        """
        n = self._heard_latest.shape[0]
        e = tx_anchors.size
        loss = self.params.packet_loss if self.noise_on else 0.0
        arrival_draws = self.rng.random((e, n)) if self.noise_on else np.ones((e, n))
        choice_draws = self.rng.random((e, n))
        return _pair_packets(self._heard_latest, tx_anchors, tx_times, listening, arrival_draws, loss, choice_draws)

    def _transmissions(self, until: float) -> tuple[np.ndarray, np.ndarray]:
        """Times (E,) and anchor indices (E,) of all packets sent before `until`, in time order."""
        half_width = self.params.tx_randomisation_s
        rounds = max(int((until - self._next_tx.min()) // (self._period - half_width)) + 1, 0)
        jitter = self.rng.uniform(-half_width, half_width, (rounds, self._next_tx.size))  # (R, K)
        return _schedule(self._next_tx, self._period, until, jitter)

    def _distance_differences(self, tag_positions: np.ndarray, drone: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Measured |p - B| - |p - A| (M,) for tags drone (M,) at tag_positions (N, 3) and anchor indices a, b (M,)."""
        m = drone.size
        if not self.noise_on or m == 0:
            exact = np.zeros((tag_positions.shape[0], self.anchors.count))
            return _differences(tag_positions, drone, a, b, self._true_positions, exact, np.zeros(m), 0.0)
        white = self.rng.standard_normal(m)
        distance_diff = _differences(
            tag_positions, drone, a, b, self._true_positions, self._multipath(tag_positions), white, self._white_std
        )
        if self.outlier_rate > 0:
            outlier = self.rng.random(m) < self.outlier_rate
            size = self.rng.uniform(self.params.outlier_min_m, self.params.outlier_max_m, m)
            sign = np.where(self.rng.random(m) < 0.5, -1.0, 1.0)
            distance_diff += np.where(outlier, size * sign, 0.0)
        return distance_diff

    def _multipath(self, tag_positions: np.ndarray) -> np.ndarray:
        """Range error (N, K) of every anchor at tag positions (N, 3): a random smooth field per anchor.

        A sum of random cosines (random Fourier features of a Gaussian kernel with the
        configured correlation length) whose variance is the multipath share of the error.
        The phases and cosines are float32 (the firmware's precision; numpy's vectorised float32
        cosine is an order of magnitude faster than float64): the error, ~1e-6 of the amplitude,
        is far below anything a TDoA measurement resolves.
        """
        k, features = self._phases.shape
        phase = tag_positions.astype(np.float32) @ self._wavevectors_flat + self._phases_flat  # (N, K * F) float32
        return np.cos(phase).reshape(-1, k, features).sum(axis=2).astype(np.float64) * self._multipath_amplitude

    def _anchor_index(self, ids: np.ndarray) -> np.ndarray:
        """Layout indices of anchor ids; names the first id the layout does not have."""
        matches = ids[:, None] == self.anchors.ids[None, :]
        missing = ~matches.any(axis=1)
        if missing.any():
            raise LpsConfigError(
                f"anchor {ids[missing][0]} is not in the layout {self.anchors.source}; add it to the anchor file"
            )
        return matches.argmax(axis=1)


@kernel
def _schedule(next_tx, period, until, jitter):
    """Packets sent before `until`, in time order: (times (E,), anchor indices (E,)); advances next_tx (K,).

    Each anchor sends at next_tx and then every period + jitter (one row of jitter (R, K) per send).
    """
    times = np.empty(jitter.size)
    anchors = np.empty(jitter.size, dtype=np.int64)
    count = 0
    for anchor in range(next_tx.shape[0]):
        sent = 0
        while next_tx[anchor] < until:
            times[count] = next_tx[anchor]
            anchors[count] = anchor
            count += 1
            next_tx[anchor] += period + jitter[sent, anchor]
            sent += 1
    order = np.argsort(times[:count], kind="mergesort")
    return times[:count][order], anchors[:count][order]


@kernel
def _pair_packets(heard, tx_anchors, tx_times, listening, arrival_draws, loss, choice_draws):
    """Pair every received packet (E events, N tags) with a partner anchor: (drone, partner, sender, time), each (M,).

    A tag listening (N,) receives event e when arrival_draws[e, i] >= loss. heard (N, K) says
    whether a tag holds anchor k's newest packet and is updated as packets arrive; a tag
    that receives event e pairs it with one of the anchors != sender it holds, picked
    uniformly by choice_draws (E, N) (the firmware's default random matching).
    Output is in event-major, tag-ascending order, i.e. in time order.
    """
    n, k = heard.shape
    events = tx_anchors.shape[0]
    drone = np.empty(events * n, dtype=np.int64)
    partner = np.empty(events * n, dtype=np.int64)
    sender_of = np.empty(events * n, dtype=np.int64)
    time_of = np.empty(events * n)
    count = 0
    for e in range(events):
        sender = tx_anchors[e]
        for i in range(n):
            received = listening[i] and arrival_draws[e, i] >= loss
            if received:
                held = 0
                for a in range(k):
                    if a != sender and heard[i, a]:
                        held += 1
                if held > 0:
                    pick = min(int(choice_draws[e, i] * held), held - 1)
                    for a in range(k):
                        if a != sender and heard[i, a]:
                            if pick == 0:
                                partner[count] = a
                                break
                            pick -= 1
                    drone[count] = i
                    sender_of[count] = sender
                    time_of[count] = tx_times[e]
                    count += 1
            heard[i, sender] = received
    return drone[:count], partner[:count], sender_of[:count], time_of[:count]


@kernel
def _differences(tag_positions, drone, a, b, anchor_positions, range_error, white, white_std):
    """|p - B| + error_B - |p - A| - error_A + white_std * white (M,) for tags drone (M,), anchors a, b (M,).

    range_error (N, K) is each anchor's range error at each tag, white (M,) standard normal draws.
    """
    out = np.empty(drone.shape[0])
    for m in range(drone.shape[0]):
        i = drone[m]
        to_a = 0.0
        to_b = 0.0
        for axis in range(3):
            da = tag_positions[i, axis] - anchor_positions[a[m], axis]
            db = tag_positions[i, axis] - anchor_positions[b[m], axis]
            to_a += da * da
            to_b += db * db
        out[m] = (np.sqrt(to_b) + range_error[i, b[m]]) - (np.sqrt(to_a) + range_error[i, a[m]]) + white_std * white[m]
    return out
