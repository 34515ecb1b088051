"""The S/KS mixed-sensitivity generalized plant (Figure 3.4): the agent, W_s on the tracking error, W_ks on the control."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.lpv.state_space import StateSpace


@dataclass(frozen=True)
class GeneralizedPlant:
    """P = [A B1 B2; C1 D11 D12; C2 D21 D22 = 0] (2.11)/(2.18) with inputs [r; u] and outputs [z; e].

    A: (n, n), B1: (n, n_r), B2: (n, n_u), C1: (n_z, n), C2: (n_e, n), D11: (n_z, n_r),
    D12: (n_z, n_u), D21: (n_e, n_r); sample_time None in continuous time.
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    sample_time: float | None = None

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def n_controls(self) -> int:
        return int(self.B2.shape[1])

    @property
    def n_measurements(self) -> int:
        return int(self.C2.shape[0])

    def as_state_space(self) -> StateSpace:
        """The plant as one system with inputs [r; u] and outputs [z; e]."""
        n_e, n_u = self.n_measurements, self.n_controls
        return StateSpace(
            A=self.A,
            B=np.hstack([self.B1, self.B2]),
            C=np.vstack([self.C1, self.C2]),
            D=np.block([[self.D11, self.D12], [self.D21, np.zeros((n_e, n_u))]]),
            sample_time=self.sample_time,
        )


def mixed_sensitivity_plant(agent: StateSpace, w_s: StateSpace, w_ks: StateSpace) -> GeneralizedPlant:
    """The S/KS generalized plant of the tracking loop (Figure 3.4): z = [W_s e; W_ks u], e = r - y.

    agent: strictly proper, inputs u (n_u), outputs y (n_y); w_s: n_y -> n_y; w_ks: n_u -> n_u.
    State order [agent; W_s; W_ks]. Minimising ||T_zr|| shapes S by W_s and K S by W_ks.
    """
    if np.any(agent.D != 0.0):
        raise ValueError("the agent model must be strictly proper (D = 0) for the S/KS plant")
    n_g, n_s, n_k = agent.n_states, w_s.n_states, w_ks.n_states
    n_y, n_u = agent.C.shape[0], agent.B.shape[1]
    A = np.block(
        [
            [agent.A, np.zeros((n_g, n_s)), np.zeros((n_g, n_k))],
            [-w_s.B @ agent.C, w_s.A, np.zeros((n_s, n_k))],
            [np.zeros((n_k, n_g)), np.zeros((n_k, n_s)), w_ks.A],
        ]
    )
    B1 = np.vstack([np.zeros((n_g, n_y)), w_s.B, np.zeros((n_k, n_y))])
    B2 = np.vstack([agent.B, np.zeros((n_s, n_u)), w_ks.B])
    C1 = np.block(
        [
            [-w_s.D @ agent.C, w_s.C, np.zeros((n_y, n_k))],
            [np.zeros((n_u, n_g)), np.zeros((n_u, n_s)), w_ks.C],
        ]
    )
    D11 = np.vstack([w_s.D, np.zeros((n_u, n_y))])
    D12 = np.vstack([np.zeros((n_y, n_u)), w_ks.D])
    C2 = np.hstack([-agent.C, np.zeros((n_y, n_s + n_k))])
    D21 = np.eye(n_y)
    return GeneralizedPlant(A, B1, B2, C1, C2, D11, D12, D21, agent.sample_time)
