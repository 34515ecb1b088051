"""The TDoA engine's logged pair (firmware tdoaEngine.tdoa): the distance difference of the anchor pair the params
tdoaEngine.logId / logOthrId select, as each drone's tag last measured it, from the LPS model.

The firmware logs |p - B| - |p - A| for A = logId, B = logOthrId (tdoaEngine.c enqueueTDOA) and keeps the
last value until the pair is measured again; here a drone measures the pair whenever it holds the latest
packets of both anchors, with the LPS model's noise and outliers.
"""

from __future__ import annotations

import numpy as np


SELECTORS = ("tdoaEngine.logId", "tdoaEngine.logOthrId")


class TdoaEngineLog:
    """tdoaEngine.tdoa of N drones over an LPS (sim.lps.Tdoa3Lps) and their param store; draws from its own rng."""

    def __init__(self, lps: object, params: object, rng: np.random.Generator):
        self.lps = lps
        self.params = params
        self.rng = rng
        self.last = np.zeros(params.n)  # (N,) what each drone logs until its pair is measured again

    def values(self, positions: np.ndarray) -> np.ndarray:
        """(N,) the logged TDoA, m, for drones at true positions (N, 3)."""
        ids = [int(a) for a in self.lps.anchors.ids]
        first, other = (np.asarray(self.params.column(name), dtype=np.int64) for name in SELECTORS)
        heard = self.lps.heard_latest
        truth = self.lps.true_anchors
        for drone in range(self.params.n):
            a, b = int(first[drone]), int(other[drone])
            if a == b or a not in ids or b not in ids or heard is None:
                continue
            ka, kb = ids.index(a), ids.index(b)
            if not (heard[drone, ka] and heard[drone, kb]):
                continue
            value = float(np.linalg.norm(positions[drone] - truth[kb]) - np.linalg.norm(positions[drone] - truth[ka]))
            if self.lps.noise_on:
                value += self.lps.std_m * self.rng.standard_normal()
                if self.rng.random() < self.lps.outlier_rate:
                    p = self.lps.params
                    value += self.rng.uniform(p.outlier_min_m, p.outlier_max_m) * self.rng.choice((-1.0, 1.0))
            self.last[drone] = value
        return self.last.copy()
