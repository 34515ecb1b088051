"""Theorem 5.1's certificate for one mission (`cfswarm certify`, cfswarm.certify_cli, prints it).

c_V and c_Psi are the Lipschitz constants of the mission's flocking potential and field gradients
(Assumptions 3, 4); gamma is identified from the SIL at the mission's operating point (reference
velocity p -> position error e_q = x - q, fitted by cfswarm.lpv.certificate's ARX tools, its gain
from the bounded-real LMI) unless given. The swarm comes from cfswarm.backend, as every flight's.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cfswarm.backend import open_simulated
from cfswarm.fields import ScalarField
from cfswarm.flocking import PairPotential, sigma_norm_of_scalar
from cfswarm.lpv.certificate import (
    SETTINGS,
    FlockingCertificate,
    IdentificationError,
    chirp_reference,
    fit_stable_arx,
    laplacian_norm_bound,
)
from cfswarm.lpv.l2_gain import lti_l2_gain
from cfswarm.lpv.lmi import DEFAULT_SOLVER
from cfswarm.lpv.state_space import StateSpace
from cfswarm.mission import Mission
from cfswarm.swarm_state import References
from firmware_params import load_param_file


def potential_lipschitz(potential: PairPotential, n_agents: int, dimension: int, samples: int = 20001) -> float:
    """c_V of Assumption 3: Lipschitz constant of the flocking force map q -> -grad V(q) over the swarm.

    One pair's force is f(z) = g(|z|) z/|z| with g(s) = phi_alpha(||s||_sigma) d||s||_sigma/ds; its
    Jacobian has eigenvalues g'(s) (radial) and g(s)/s (tangential). The swarm's Jacobian is
    a Laplacian-weighted sum of these, so c_V <= ||L|| bound x sup_s max(|g'|, |g/s|).
    """
    s = np.linspace(1e-6, 1.5 * potential.r, samples)
    sigma = sigma_norm_of_scalar(s, potential.epsilon)
    g = potential.action(sigma) * s / np.sqrt(1.0 + potential.epsilon * s * s)
    pair = max(float(np.max(np.abs(np.gradient(g, s)))), float(np.max(np.abs(g / s))))
    return laplacian_norm_bound(n_agents, dimension) * pair


def field_lipschitz(field: ScalarField, arena_min: np.ndarray, arena_max: np.ndarray, dimension: int, height: float, points: int = 201) -> float:
    """c_Psi of Assumption 4: the largest spectral norm of the field's Hessian over the arena (grid of points^m)."""
    axes = [np.linspace(arena_min[k], arena_max[k], points) for k in range(2)]
    grid = np.stack(np.meshgrid(*axes), axis=-1).reshape(-1, 2)
    q = np.column_stack([grid, np.full(grid.shape[0], height)])
    hessian = field.hessian(q)[:, :dimension, :dimension]  # (M, m, m)
    return float(np.max(np.abs(np.linalg.eigvalsh(hessian))))


def identify_tracking_gain(mission: Mission, seed: int = 1, solver: str = DEFAULT_SOLVER,
                           excitation_s: float | None = None) -> tuple[float, StateSpace]:
    """Identify the SIL agents' tracking loop at the mission's hover point and return its L2 gain (p -> e_q) and model.

    The agents of the mission's [sim] agent_model take off at their start positions, then track a
    chirp along x (settings in firmware_params/lpv/certificate.yaml) as full-state references at
    the mission's rate; the best stable ARX model up to the maximum order is fitted on block means
    and its gain comes from the bounded-real LMI.
    """
    anchors = mission.anchors
    try:
        transport = open_simulated(dataclasses.replace(mission, sim=dataclasses.replace(mission.sim, seed=seed)),
                                   realtime=False)
    except ModuleNotFoundError as exc:
        raise IdentificationError(
            f"the simulator for agent_model {mission.sim.agent_model!r} is not available ({exc}); "
            "pass --gamma with a known tracking-loop gain, or certify a mission with another agent model"
        ) from None
    dt = 1.0 / mission.rate_hz
    n = mission.n_agents
    hover = np.column_stack([mission.starts[:, :2], np.full(n, mission.takeoff_height_m)])
    times = np.arange(0.0, excitation_s or SETTINGS.excitation_s, dt)
    position, velocity, acceleration = chirp_reference(
        times, SETTINGS.chirp_speed_mps, SETTINGS.chirp_low_hz, SETTINGS.chirp_high_hz, SETTINGS.fade_in_s
    )
    errors = np.empty((n, times.size))
    with transport:
        transport.connect()
        transport.configure(load_param_file(mission.params_file), anchors)
        for _ in range(int(SETTINGS.convergence_wait_s / dt)):
            if transport.estimator_converged().all():
                break
            transport.advance(dt)
        transport.takeoff(mission.takeoff_height_m, mission.takeoff_duration_s)
        elapsed = 0.0
        while elapsed < mission.takeoff_hold_s:
            elapsed += dt
            transport.advance(dt)
        for k in range(times.size):
            reference = hover.copy()
            reference[:, 0] += position[k]
            ref_velocity = np.zeros((n, 3))
            ref_velocity[:, 0] = velocity[k]
            ref_acceleration = np.zeros((n, 3))
            ref_acceleration[:, 0] = acceleration[k]
            transport.send(References(reference, ref_velocity, ref_acceleration))
            transport.advance(dt)
            state = transport.states()
            errors[:, k] = state.positions[:, 0] - reference[:, 0]
        transport.land(mission.land_duration_s)
        for _ in range(int(mission.land_duration_s / dt) + 1):
            transport.advance(dt)
    if not np.all(np.isfinite(errors)):
        raise IdentificationError("the SIL lost some agents' states during the identification run; check [sim] faults")
    # Fit at fit_samples_per_cycle samples per cycle of the highest excited frequency (block means),
    # so the model's band ends near the excited one instead of extrapolating noise up to the tick's Nyquist.
    block = max(1, int(round(mission.rate_hz / (SETTINGS.fit_samples_per_cycle * SETTINGS.chirp_high_hz))))
    usable = (times.size // block) * block
    inputs = np.broadcast_to(velocity[:usable].reshape(-1, block).mean(axis=1), (n, usable // block))
    outputs = errors[:, :usable].reshape(n, -1, block).mean(axis=2)
    model = fit_stable_arx(inputs, outputs, SETTINGS.max_model_order, dt * block)
    return lti_l2_gain(model, solver=solver).gamma, model


def certify(mission: Mission, gamma: float | None = None, seed: int = 1, solver: str = DEFAULT_SOLVER) -> FlockingCertificate:
    """Theorem 5.1 for a loaded mission; gamma identified from the SIL unless given."""
    source = "given"
    if gamma is None:
        gamma, _ = identify_tracking_gain(mission, seed=seed, solver=solver)
        source = f"identified from the {mission.sim.agent_model} SIL, p -> x - q"
    dimension = mission.dimension
    c_psi = field_lipschitz(mission.field, mission.arena_min, mission.arena_max, dimension, mission.takeoff_height_m)
    return FlockingCertificate(
        gamma=gamma,
        damping=mission.flocking.c,
        c_v=potential_lipschitz(mission.flocking.potential, mission.n_agents, dimension),
        c_psi=c_psi,
        laplacian_norm=laplacian_norm_bound(mission.n_agents, dimension),
        gamma_source=source,
    )
