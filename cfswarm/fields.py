"""Scalar fields Psi(q) for the missions: quadratic (5.28), Gaussian (5.36) and sums of them (5.37).

Every field is evaluated for M points at once (q: (M, m), m = 2 or 3) with analytic gradient
and Hessian. `sense` says where the source is (Remark 5.1): "min" fields are used as they are,
"max" fields are sought by the navigation on -Psi. Optional spatial white noise at a given
SNR (dB) corrupts measured values only, drawn from the generator passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cfswarm.jit import kernel


@dataclass(frozen=True)
class QuadraticField:
    """Psi(q) = offset + sum_k w_k (q_k - c_k)^2, the field of the flight experiment and of (5.28)."""

    center: np.ndarray  # (m,)
    weights: np.ndarray  # (m,)
    offset: float = 0.0

    def value(self, q: np.ndarray) -> np.ndarray:
        return _evaluate(q, self.center, self.weights, self.offset, False)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        grad = np.zeros(q.shape)
        m = self.center.size
        grad[..., :m] = 2.0 * self.weights * (q[..., :m] - self.center)
        return grad

    def hessian(self, q: np.ndarray) -> np.ndarray:
        dim = q.shape[-1]
        hess = np.zeros(q.shape[:-1] + (dim, dim))
        m = self.center.size
        idx = np.arange(m)
        hess[..., idx, idx] = 2.0 * self.weights
        return hess

    def extrema(self) -> np.ndarray:
        return self.center[None, :].copy()


@dataclass(frozen=True)
class GaussianField:
    """Psi(q) = A exp(-sum_k w_k (q_k - c_k)^2), the single plume of (5.36)."""

    center: np.ndarray  # (m,)
    weights: np.ndarray  # (m,)
    amplitude: float = 1.0

    def value(self, q: np.ndarray) -> np.ndarray:
        return _evaluate(q, self.center, self.weights, self.amplitude, True)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        m = self.center.size
        d = q[..., :m] - self.center
        value = self.amplitude * np.exp(-np.sum(self.weights * d * d, axis=-1))
        grad = np.zeros(q.shape)
        grad[..., :m] = -2.0 * self.weights * d * value[..., None]
        return grad

    def hessian(self, q: np.ndarray) -> np.ndarray:
        m = self.center.size
        dim = q.shape[-1]
        d = q[..., :m] - self.center
        value = self.amplitude * np.exp(-np.sum(self.weights * d * d, axis=-1))
        wd = self.weights * d  # (..., m)
        hess = np.zeros(q.shape[:-1] + (dim, dim))
        block = 4.0 * wd[..., :, None] * wd[..., None, :]
        idx = np.arange(m)
        block[..., idx, idx] -= 2.0 * self.weights
        hess[..., :m, :m] = block * value[..., None, None]
        return hess

    def extrema(self) -> np.ndarray:
        return self.center[None, :].copy()


def _evaluate(q: np.ndarray, center: np.ndarray, weights: np.ndarray, scale: float, gaussian: bool) -> np.ndarray:
    """Values at points q (..., dim) through one compiled pass over the flattened points: the field sensor
    reads a few drones every tick, where numpy's per-call overhead would be most of the cost."""
    q = np.asarray(q, dtype=float)
    points = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    out = np.empty(points.shape[0])
    _values(points, np.ascontiguousarray(center, dtype=float), np.ascontiguousarray(weights, dtype=float),
            float(scale), gaussian, out)
    return out.reshape(q.shape[:-1])


@kernel
def _values(points, center, weights, scale, gaussian, out):
    """out (M,) := A exp(-s) (Gaussian, A = scale) or offset + s (quadratic, offset = scale), s = sum_k w_k (q_k - c_k)^2."""
    for i in range(points.shape[0]):
        total = 0.0
        for k in range(center.shape[0]):
            d = points[i, k] - center[k]
            total += d * d * weights[k]
        out[i] = scale * math.exp(-total) if gaussian else scale + total


FieldTerm = QuadraticField | GaussianField


@dataclass(frozen=True)
class SumField:
    """A sum of quadratic and Gaussian terms, e.g. the two-source field (5.37)."""

    terms: tuple[FieldTerm, ...]

    def value(self, q: np.ndarray) -> np.ndarray:
        return sum(term.value(q) for term in self.terms)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        return sum(term.gradient(q) for term in self.terms)

    def hessian(self, q: np.ndarray) -> np.ndarray:
        return sum(term.hessian(q) for term in self.terms)

    def extrema(self) -> np.ndarray:
        return np.vstack([term.extrema() for term in self.terms])


@dataclass(frozen=True)
class ScalarField:
    """A field with its source's sense and measurement noise: what a mission explores.

    `signed_*` give the field the navigation minimises (Psi for sense "min", -Psi for "max").
    """

    shape: QuadraticField | GaussianField | SumField
    sense: str = "min"
    noise_snr_db: float | None = None
    noise_reference: float = 1.0  # mean signal power over the arena, set by the mission

    @property
    def sign(self) -> float:
        return 1.0 if self.sense == "min" else -1.0

    def value(self, q: np.ndarray) -> np.ndarray:
        return self.shape.value(q)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        return self.shape.gradient(q)

    def hessian(self, q: np.ndarray) -> np.ndarray:
        return self.shape.hessian(q)

    def noise_std(self) -> float:
        """Std of the additive white noise: SNR = 10 log10(signal power / noise variance)."""
        if self.noise_snr_db is None:
            return 0.0
        return math.sqrt(self.noise_reference / 10.0 ** (self.noise_snr_db / 10.0))

    def measure(self, q: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Field values a sensor at each point reads (M,), with the configured spatial noise."""
        values = self.shape.value(q)
        std = self.noise_std()
        if std > 0.0:
            values = values + rng.normal(0.0, std, size=values.shape)
        return values

    def sources(self) -> np.ndarray:
        """(K, m) centres of the field's terms: the sources a mission may seek."""
        return self.shape.extrema()
