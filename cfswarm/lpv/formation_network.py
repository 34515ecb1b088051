"""The whole network of N agents from its modal plant: lambda -> L, the Kronecker form (4.11) of the coupled closed loop.

Every term of the modal plant (4.16) that depends on lambda comes from the formation error
e_f = lambda (r - J p), so the network plant is I_N (x) P(0) + L (x) (P(1) - P(0)), agent-major,
and closing it with I_N (x) K gives the network closed loop (4.8) the modal decomposition splits.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant
from cfswarm.lpv.state_space import StateSpace, lower_feedback


def network_plant(modal_plant: Callable[[float], GeneralizedPlant], laplacian: np.ndarray) -> GeneralizedPlant:
    """The generalized plant of N agents coupled by the Laplacian (N, N); modal_plant(lam) must be affine in lam."""
    base, unit = modal_plant(0.0), modal_plant(1.0)
    eye = np.eye(laplacian.shape[0])

    def combine(name: str) -> np.ndarray:
        constant = getattr(base, name)
        return np.kron(eye, constant) + np.kron(laplacian, getattr(unit, name) - constant)

    return GeneralizedPlant(*(combine(name) for name in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21")), base.sample_time)


def block_diagonal(controller: StateSpace, n_agents: int) -> StateSpace:
    """I_N (x) K: one copy of the controller per agent, agent-major."""
    eye = np.eye(n_agents)
    return StateSpace(*(np.kron(eye, m) for m in (controller.A, controller.B, controller.C, controller.D)), controller.sample_time)


def network_closed_loop(
    modal_plant: Callable[[float], GeneralizedPlant], controller: StateSpace, laplacian: np.ndarray
) -> StateSpace:
    """The network closed loop r -> z with every agent running the same frozen controller; states [agents' plant; controllers]."""
    plant = network_plant(modal_plant, laplacian)
    n = laplacian.shape[0]
    return lower_feedback(plant.as_state_space(), block_diagonal(controller, n), plant.n_measurements, plant.n_controls)


def modal_closed_loop(modal_plant: Callable[[float], GeneralizedPlant], controller: StateSpace, lam: float) -> StateSpace:
    """The closed-loop modal subsystem (4.19) of eigenvalue lam."""
    plant = modal_plant(lam)
    return lower_feedback(plant.as_state_space(), controller, plant.n_measurements, plant.n_controls)
