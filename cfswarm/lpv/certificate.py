"""The flocking stability certificate of Theorem 5.1: c > ((c_V + c_Psi) + (||L|| + c_Psi + c)) gamma.

The library's half, which knows no mission: the condition and its smallest damping, the bound on
||L|| through the largest possible degree of the interaction graph (Appendix A), and the
identification tools for gamma, the induced L2 gain of the agents' tracking loop (a chirp
reference, a low-order ARX model fitted by least squares). cfswarm.flocking_certificate computes
a mission's c_V and c_Psi (Assumptions 3, 4) and identifies gamma from the SIL with them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfswarm.lpv.state_space import StateSpace
from firmware_params import DATA_DIR, ConfigError, is_finite, read_yaml

CERTIFICATE_FILE = DATA_DIR / "lpv" / "certificate.yaml"


@dataclass(frozen=True)
class CertificateSettings:
    """The identification experiment and the graph-degree bound, from firmware_params/lpv/certificate.yaml."""

    chirp_speed_mps: float
    chirp_low_hz: float
    chirp_high_hz: float
    excitation_s: float
    fade_in_s: float
    fit_samples_per_cycle: int
    max_model_order: int
    convergence_wait_s: float
    max_degree: dict[int, int]


def load_certificate_settings(path: str | Path = CERTIFICATE_FILE) -> CertificateSettings:
    """Read and check the certificate settings file."""
    data = read_yaml(Path(path), "certificate settings file")
    if not isinstance(data, dict):
        raise ConfigError(path, None, "expected the tables identification and laplacian")
    ident, laplacian = data.get("identification", {}), data.get("laplacian", {})
    values = {}
    for key in ("chirp_speed_mps", "chirp_low_hz", "chirp_high_hz", "excitation_s", "fade_in_s", "convergence_wait_s"):
        value = ident.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (is_finite(value) and value > 0):
            raise ConfigError(path, f"identification.{key}", f"must be a positive finite number, got {value!r}")
        values[key] = float(value)
    for key in ("fit_samples_per_cycle", "max_model_order"):
        value = ident.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(path, f"identification.{key}", f"must be an integer >= 1, got {value!r}")
        values[key] = value
    if values["chirp_high_hz"] <= values["chirp_low_hz"]:
        raise ConfigError(path, "identification.chirp_high_hz", "must exceed chirp_low_hz")
    degrees = {}
    for dimension in (2, 3):
        value = laplacian.get(f"max_degree_{dimension}d")
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(path, f"laplacian.max_degree_{dimension}d", f"must be an integer >= 1, got {value!r}")
        degrees[dimension] = value
    return CertificateSettings(**values, max_degree=degrees)


SETTINGS = load_certificate_settings()


class IdentificationError(RuntimeError):
    """The SIL run could not produce a usable model of the tracking loop."""


@dataclass(frozen=True)
class FlockingCertificate:
    """Theorem 5.1 evaluated for one mission: the constants, the verdict and the smallest damping that would pass."""

    gamma: float
    damping: float
    c_v: float
    c_psi: float
    laplacian_norm: float
    gamma_source: str

    @property
    def holds(self) -> bool:
        return theorem_5_1_holds(self.damping, self.gamma, self.c_v, self.c_psi, self.laplacian_norm)

    @property
    def smallest_damping(self) -> float | None:
        return smallest_damping(self.gamma, self.c_v, self.c_psi, self.laplacian_norm)

    def summary(self) -> str:
        """A few lines for the pilot: the numbers, the verdict and what would make it hold."""
        rhs = ((self.c_v + self.c_psi) + (self.laplacian_norm + self.c_psi + self.damping)) * self.gamma
        lines = [
            f"tracking-loop L2 gain gamma = {self.gamma:.4f}  ({self.gamma_source})",
            f"c_V = {self.c_v:.4f}   c_Psi = {self.c_psi:.4f}   ||L|| <= {self.laplacian_norm:.1f}",
            f"Theorem 5.1: c = {self.damping:.4f} {'>' if self.holds else '<='} "
            f"((c_V + c_Psi) + (||L|| + c_Psi + c)) gamma = {rhs:.4f}: "
            + ("the condition HOLDS, the references stay bounded" if self.holds else "the condition does NOT hold"),
        ]
        minimum = self.smallest_damping
        if minimum is None:
            lines.append("no damping c can satisfy it: gamma >= 1, so the tracking loop must get faster first")
        else:
            lines.append(f"smallest damping for which it holds: c > {minimum:.4f}")
        return "\n".join(lines)


def theorem_5_1_holds(damping: float, gamma: float, c_v: float, c_psi: float, laplacian_norm: float) -> bool:
    """c > ((c_V + c_Psi) + (||L_(m)|| + c_Psi + c)) gamma, the condition of Theorem 5.1."""
    return damping > ((c_v + c_psi) + (laplacian_norm + c_psi + damping)) * gamma


def smallest_damping(gamma: float, c_v: float, c_psi: float, laplacian_norm: float) -> float | None:
    """The bound c* with Theorem 5.1 holding exactly for c > c*; None when gamma >= 1 (c is on both sides).

    c (1 - gamma) > (c_V + 2 c_Psi + ||L||) gamma, so c* = (c_V + 2 c_Psi + ||L||) gamma / (1 - gamma).
    """
    if gamma >= 1.0:
        return None
    return (c_v + 2.0 * c_psi + laplacian_norm) * gamma / (1.0 - gamma)


def laplacian_norm_bound(n_agents: int, dimension: int) -> float:
    """||L_(m)|| <= 2 max degree (Gershgorin, adjacency weights a_ij <= 1), the degree capped by the lattice bound."""
    degree = min(n_agents - 1, SETTINGS.max_degree[dimension])
    return 2.0 * degree


def fit_arx(inputs: np.ndarray, outputs: np.ndarray, order: int, sample_time: float) -> tuple[StateSpace, float]:
    """A discrete SISO model y(k) = -sum a_i y(k-i) + sum b_i u(k-i) fitted by least squares, and its residual RMS.

    inputs, outputs: (E, K) E experiments of K samples each, stacked into one regression.
    """
    rows, targets = [], []
    for u, y in zip(inputs, outputs, strict=True):
        for k in range(order, u.size):
            rows.append(np.concatenate([-y[k - order : k][::-1], u[k - order : k][::-1]]))
            targets.append(y[k])
    regressors, targets = np.array(rows), np.array(targets)
    theta, *_ = np.linalg.lstsq(regressors, targets, rcond=None)
    residual = float(np.sqrt(np.mean((regressors @ theta - targets) ** 2)))
    a, b = theta[:order], theta[order:]
    # observable canonical form of (b_1 z^(n-1) + ... + b_n) / (z^n + a_1 z^(n-1) + ... + a_n)
    A = np.zeros((order, order))
    A[:, 0] = -a
    A[:-1, 1:] = np.eye(order - 1)
    C = np.zeros((1, order))
    C[0, 0] = 1.0
    return StateSpace(A, b.reshape(order, 1), C, np.zeros((1, 1)), sample_time), residual


def fit_stable_arx(inputs: np.ndarray, outputs: np.ndarray, max_order: int, sample_time: float) -> StateSpace:
    """The ARX model of order 1..max_order with the smallest residual among the stable ones."""
    stable = []
    for order in range(1, max_order + 1):
        model, residual = fit_arx(inputs, outputs, order, sample_time)
        if model.is_stable():
            stable.append((residual, order, model))
    if not stable:
        raise IdentificationError("every fitted tracking-loop model is unstable; lengthen the run (more excitation)")
    return min(stable, key=lambda item: (item[0], item[1]))[2]


def chirp_reference(
    times: np.ndarray, amplitude_speed: float, f_low: float, f_high: float, fade_in_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration (K,) of a log chirp whose speed amplitude rises from rest over fade_in_s to amplitude_speed (m/s)."""
    duration = times[-1] - times[0]
    ratio = f_high / f_low
    frequency = f_low * ratio ** ((times - times[0]) / duration)
    phase = 2 * np.pi * f_low * duration / np.log(ratio) * (ratio ** ((times - times[0]) / duration) - 1.0)
    envelope = np.sin(0.5 * np.pi * np.clip((times - times[0]) / fade_in_s, 0.0, 1.0)) ** 2
    amplitude = envelope * amplitude_speed / (2 * np.pi * frequency)
    position = amplitude * np.sin(phase)
    velocity = np.gradient(position, times)
    acceleration = np.gradient(velocity, times)
    return position, velocity, acceleration
