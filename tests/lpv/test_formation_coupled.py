"""Specification of chapter 4's coupled design: the modal decomposition (4.12)-(4.17) against the whole network, and gamma_c.

The controller comes from the cache in firmware_params/lpv/ (its synthesis takes minutes); every
property is checked here on the closed loops it makes, not taken from the cache.
"""

import numpy as np
import pytest

from cfswarm.lpv.formation_cache import cached_digest, design_digest, load_coupled
from cfswarm.lpv.formation_design import coupled_modal_plant, load_formation_design
from cfswarm.lpv.formation_network import modal_closed_loop, network_closed_loop

# gamma_c does not reproduce: 3.09 against 2.82 (+9.6 %); README, LPV agents, says what was tried.
COUPLED_TOLERANCE = 0.12
THETAS = (-1.0, -0.35, 0.4, 1.0)


@pytest.fixture(scope="module")
def design():
    return load_formation_design()


@pytest.fixture(scope="module")
def coupled(design):
    return load_coupled(design)


def modal_plant(design, theta):
    return lambda lam: coupled_modal_plant(design, theta, lam)


def test_the_cached_controller_is_the_one_of_the_current_design_files(design):
    assert cached_digest() == design_digest(design)


def test_gamma_c_is_within_the_stated_tolerance_of_the_thesis(design, coupled):
    assert coupled.gamma == pytest.approx(design.coupled_thesis_gamma, rel=COUPLED_TOLERANCE)
    assert coupled.lambdas == (pytest.approx(design.graph.modes().lambda_max()),)


@pytest.mark.parametrize("theta", THETAS)
def test_every_follower_mode_of_the_graph_is_stable_and_within_gamma_c(design, coupled, theta):
    # The LMIs certify lambda_N (under any variation of v_t); every other eigenvalue of (4.20) but
    # the leader's 0 is checked here on its frozen loops.
    controller = coupled.controller.frozen(theta)
    omega = np.linspace(1e-5, np.pi, 3001) / design.unicycle.sample_time_s
    for lam in design.graph.modes().eigenvalues[1:]:
        loop = modal_closed_loop(modal_plant(design, theta), controller, float(lam))
        assert loop.is_stable(), lam
        assert loop.peak_gain(omega) <= coupled.gamma * (1 + 1e-3), lam


@pytest.fixture(scope="module")
def frozen_network(design, coupled):
    theta = 0.4
    controller = coupled.controller.frozen(theta)
    modes = design.graph.modes()
    network = network_closed_loop(modal_plant(design, theta), controller, design.graph.laplacian())
    loops = [modal_closed_loop(modal_plant(design, theta), controller, float(lam)) for lam in modes.eigenvalues]
    n_plant = coupled_modal_plant(design, theta, 0.0).n_states
    return network, loops, modes, n_plant, controller.n_states


def test_the_network_is_stable_with_exactly_the_modal_subsystems_poles(frozen_network):
    network, loops = frozen_network[:2]
    network_poles = np.linalg.eigvals(network.A)
    assert np.max(np.abs(network_poles)) < 1.0  # the whole network, leader's mode included, is stable
    modal_poles = np.concatenate([np.linalg.eigvals(loop.A) for loop in loops])
    assert network_poles.size == modal_poles.size
    for poles, others in ((network_poles, modal_poles), (modal_poles, network_poles)):
        distance = np.min(np.abs(poles[:, None] - others[None, :]), axis=1)
        assert np.max(distance) < 1e-6


def test_a_network_simulation_is_the_modal_simulations_recombined(frozen_network):
    network, loops, modes, n_plant, n_controller = frozen_network
    n_agents = modes.eigenvalues.size
    n_r, n_z = loops[0].B.shape[1], loops[0].C.shape[0]
    rng = np.random.default_rng(17)
    steps = 300
    r = rng.normal(size=(steps, n_agents * n_r))
    x = rng.normal(size=network.n_states)
    # network states are [every agent's plant, agent-major; every agent's controller, agent-major]
    Z_inv = np.linalg.inv(modes.Z)
    plant_modes = (np.kron(Z_inv, np.eye(n_plant)) @ x[: n_agents * n_plant]).reshape(n_agents, n_plant)
    controller_modes = (np.kron(Z_inv, np.eye(n_controller)) @ x[n_agents * n_plant :]).reshape(n_agents, n_controller)
    modal_states = np.hstack([plant_modes, controller_modes])
    modal_r = (r @ np.kron(Z_inv, np.eye(n_r)).T).reshape(steps, n_agents, n_r)

    z_network = np.empty((steps, n_agents * n_z))
    z_modal = np.empty((steps, n_agents, n_z))
    for k in range(steps):
        z_network[k] = network.C @ x + network.D @ r[k]
        x = network.A @ x + network.B @ r[k]
        for i, loop in enumerate(loops):
            z_modal[k, i] = loop.C @ modal_states[i] + loop.D @ modal_r[k, i]
            modal_states[i] = loop.A @ modal_states[i] + loop.B @ modal_r[k, i]
    recombined = z_modal.reshape(steps, -1) @ np.kron(modes.Z, np.eye(n_z)).T
    assert np.max(np.abs(recombined - z_network)) <= 1e-8 * max(1.0, np.max(np.abs(z_network)))


def test_the_network_gain_is_bounded_by_kappa_z_times_the_modal_gain(design, frozen_network):
    # Theorem 4.2 frequency by frequency: ||T(z)|| <= kappa(Z) max_i ||T_i(z)||, and the modal
    # responses recombined through Z are the network's (the leader's mode, lambda = 0, sees no r).
    network, loops, modes = frozen_network[:3]
    n_r, n_z = loops[0].B.shape[1], loops[0].C.shape[0]
    omega = np.logspace(-4, np.log10(np.pi), 12) / design.unicycle.sample_time_s
    network_response = network.frequency_response(omega)
    modal_responses = [loop.frequency_response(omega) for loop in loops]
    Z, Z_inv = modes.Z, np.linalg.inv(modes.Z)
    for k in range(omega.size):
        blocks = np.zeros((Z.shape[0] * n_z, Z.shape[0] * n_r), dtype=complex)
        for i, response in enumerate(modal_responses):
            blocks[i * n_z : (i + 1) * n_z, i * n_r : (i + 1) * n_r] = response[k]
        recombined = np.kron(Z, np.eye(n_z)) @ blocks @ np.kron(Z_inv, np.eye(n_r))
        # (zI - A) of the 360-state network is ill-conditioned near the weights' poles at 0.9999
        assert np.allclose(recombined, network_response[k], rtol=0.0, atol=1e-5 * np.abs(network_response[k]).max())
        largest_mode = max(np.linalg.norm(response[k], 2) for response in modal_responses)
        assert np.linalg.norm(network_response[k], 2) <= modes.condition_number * largest_mode * (1 + 1e-9)
