"""State-space systems (A, B, C, D) in continuous or discrete time, and the first-order shaping filters."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.lpv.parameters import FirstOrderWeight


@dataclass(frozen=True)
class StateSpace:
    """x' = A x + B w, z = C x + D w; `sample_time` is None in continuous time, T_s (s) in discrete time.

    A: (n, n), B: (n, n_in), C: (n_out, n), D: (n_out, n_in).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    sample_time: float | None = None

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def is_discrete(self) -> bool:
        return self.sample_time is not None

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """G(j omega) (continuous) or G(e^{j omega T_s}) (discrete) for omega: (K,) rad/s; returns (K, n_out, n_in)."""
        points = np.exp(1j * omega * self.sample_time) if self.is_discrete else 1j * omega
        eye = np.eye(self.n_states)
        resolvent = np.linalg.solve(points[:, None, None] * eye - self.A, np.broadcast_to(self.B, (omega.size,) + self.B.shape))
        return self.C @ resolvent + self.D

    def peak_gain(self, omega: np.ndarray) -> float:
        """The largest singular value of the frequency response over the given frequencies (a lower bound on H-inf)."""
        return float(np.max(np.linalg.svd(self.frequency_response(omega), compute_uv=False)))

    def is_stable(self) -> bool:
        """All poles in the open left half-plane (continuous) or the open unit disc (discrete)."""
        poles = np.linalg.eigvals(self.A)
        return bool(np.all(np.abs(poles) < 1.0)) if self.is_discrete else bool(np.all(poles.real < 0.0))


def first_order_filter(weight: FirstOrderWeight, channels: int, sample_time: float | None = None) -> StateSpace:
    """A diagonal bank of `channels` copies of a first-order weight as one state-space system.

    (a s + b)/(s + c) = a + k/(s + c) and (b0 + b1 z^-1)/(1 + a1 z^-1) = b0 + k/(z + a1), with the
    residue k split evenly between B and C (a balanced realisation) so that the LMIs stay well scaled
    even for poles as slow as 1e-4 rad/s or as fast as 1e4 rad/s, as in (3.12).
    """
    if weight.discrete != (sample_time is not None):
        raise ValueError("a discrete-time weight needs the sample time, a continuous-time one must not get it")
    lead, trail = weight.numerator
    pole_coefficient = weight.denominator[1]
    residue = trail - lead * pole_coefficient
    eye = np.eye(channels)
    return StateSpace(
        A=-pole_coefficient * eye,
        B=np.sqrt(abs(residue)) * eye,
        C=np.sign(residue) * np.sqrt(abs(residue)) * eye,
        D=lead * eye,
        sample_time=sample_time,
    )


def lower_feedback(plant: StateSpace, controller: StateSpace, n_measurements: int, n_controls: int) -> StateSpace:
    """The closed loop F_l(plant, controller) for a plant with last inputs u, last outputs e and D22 = 0 (2.13), (2.20).

    plant: inputs [w; u], outputs [z; e]; controller: input e, output u.
    """
    n_w = plant.B.shape[1] - n_controls
    n_z = plant.C.shape[0] - n_measurements
    A, B1, B2 = plant.A, plant.B[:, :n_w], plant.B[:, n_w:]
    C1, C2 = plant.C[:n_z], plant.C[n_z:]
    D11, D12 = plant.D[:n_z, :n_w], plant.D[:n_z, n_w:]
    D21, D22 = plant.D[n_z:, :n_w], plant.D[n_z:, n_w:]
    if np.any(D22 != 0.0):
        raise ValueError("lower_feedback needs a strictly proper plant from u to e (D22 = 0)")
    Ak, Bk, Ck, Dk = controller.A, controller.B, controller.C, controller.D
    A_cl = np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]])
    B_cl = np.vstack([B1 + B2 @ Dk @ D21, Bk @ D21])
    C_cl = np.hstack([C1 + D12 @ Dk @ C2, D12 @ Ck])
    D_cl = D11 + D12 @ Dk @ D21
    return StateSpace(A_cl, B_cl, C_cl, D_cl, plant.sample_time)
