"""The in-process network of the coupled design against the modal decomposition (4.12)-(4.19) it was synthesised on.

With the agents' frames held at heading 0 the coupled followers' network is linear; linearised by
finite differences of its whole state, its spectrum must hold every modal loop's (4.19) at the
follower eigenvalues lambda_2..lambda_N of Figure 4.6's Laplacian, the weights aside (they are
synthesis only), and nothing unstable.
"""

from __future__ import annotations

import numpy as np
import pytest

import cfswarm.formation.network as network_module
from cfswarm.formation.flight import network_design
from cfswarm.formation.mission_file import load_formation_mission
from cfswarm.formation.network import FormationNetwork, NetworkState
from cfswarm.formation.obstacles import Obstacles
from cfswarm.lpv.formation_cache import load_coupled
from cfswarm.lpv.formation_design import TRACKING, coupled_modal_plant, load_formation_design, weight_system
from cfswarm.lpv.formation_network import modal_closed_loop

FOLLOWER_FIELDS = ("position", "body_velocity", "coupled_state", "virtual", "virtual_body", "filter_state")
REST = 0.0  # v_t of the formation at rest, where the schedule stays while the frames are held


@pytest.fixture(scope="module")
def linearised():
    """(M, the design): the follower network's one-sample map x(k+1) = M x(k) about the formation at rest."""
    mission = load_formation_mission("formation-leader-follower")
    patch = pytest.MonkeyPatch()
    patch.setattr(network_module, "to_body", lambda heading, vectors: vectors)
    patch.setattr(network_module, "to_world", lambda heading, vectors: vectors)
    try:
        design = network_design(mission)
        none = Obstacles(np.zeros((0, 2)), np.zeros(0), 0.0, 1.0, 1.0)
        rest = FormationNetwork(design, none, mission.offsets.copy(), np.zeros(mission.n_agents)).state
        followers = np.flatnonzero(np.arange(mission.n_agents) != mission.leader)

        def flat(state: NetworkState) -> np.ndarray:
            return np.concatenate([getattr(state, name)[followers].ravel() for name in FOLLOWER_FIELDS])

        def unflat(vector: np.ndarray) -> NetworkState:
            fields, at = {}, 0
            for name in FOLLOWER_FIELDS:
                array = getattr(rest, name).copy()
                size = array[followers].size
                array[followers] = vector[at: at + size].reshape(array[followers].shape)
                fields[name] = array
                at += size
            return rest._replace(**fields)

        def step(vector: np.ndarray) -> np.ndarray:
            net = FormationNetwork(design, none, mission.offsets.copy(), np.zeros(mission.n_agents))
            net.state = unflat(vector)
            net.step(mission.offsets[mission.leader], net.state.position)
            return flat(net.state)

        origin = flat(rest)
        base = step(origin)
        columns = [step(origin + unit) - base for unit in np.eye(origin.size)]
        return np.array(columns).T
    finally:
        patch.undo()


def core_poles(lam: float) -> np.ndarray:
    """The modal loop's (4.19) poles at lam without its weights' (W_f, W_t, W_ut act on the loop's signals only)."""
    design = load_formation_design()
    controller = load_coupled(design, rotation=TRACKING).controller.frozen(REST)
    loop = modal_closed_loop(lambda value: coupled_modal_plant(design, REST, value, TRACKING), controller, lam)
    poles = list(np.linalg.eigvals(loop.A))
    for weight in (design.w_f, design.w_t, design.w_ut):
        for pole in np.diag(weight_system(weight, design).A):
            poles.pop(int(np.argmin(np.abs(np.array(poles) - pole))))
    return np.array(poles)


def test_the_network_holds_every_modal_subsystems_poles(linearised):
    network_poles = np.linalg.eigvals(linearised)
    modes = load_formation_design().graph.modes().eigenvalues[1:]
    worst = max(np.min(np.abs(network_poles - pole)) for lam in modes for pole in core_poles(float(lam)))
    assert worst < 1e-6


def test_the_linear_follower_network_is_marginally_stable_at_most(linearised):
    """The reference's increments keep one constant per follower and axis (poles at 1); nothing grows."""
    magnitudes = np.abs(np.linalg.eigvals(linearised))
    assert magnitudes.max() < 1.0 + 1e-9
    assert np.sum(magnitudes > 1.0 - 1e-9) == 2 * 14
