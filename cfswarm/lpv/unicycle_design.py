"""The thesis's two unicycle tracking-loop designs as ready problems: continuous-time S/KS (3.12) and discrete-time (4.23)."""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.lmi import DEFAULT_SOLVER
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant, mixed_sensitivity_plant
from cfswarm.lpv.parameters import UnicycleDesign
from cfswarm.lpv.scheduling import PolynomialBasis, SchedulingRange
from cfswarm.lpv.state_space import first_order_filter, lower_feedback
from cfswarm.lpv.synthesis_ct import ContinuousSynthesis, synthesize_gridded
from cfswarm.lpv.synthesis_dt import PolytopicSynthesis, synthesize_polytopic
from cfswarm.lpv.unicycle_model import N_INPUTS, N_OUTPUTS, handle_point_lpv, handle_point_lpv_discrete


def scheduling_range(design: UnicycleDesign) -> SchedulingRange:
    """rho = v_t in [rho_min, rho_max] with its rate bound, from the design file."""
    return SchedulingRange("v_t", design.rho_min, design.rho_max, design.rate_bound)


def continuous_plant(design: UnicycleDesign, rho: float) -> GeneralizedPlant:
    """The S/KS generalized plant of (3.10) with the weights (3.12), frozen at rho = v_t."""
    w_s = first_order_filter(design.w_s, N_OUTPUTS)
    w_ks = first_order_filter(design.w_ks, N_INPUTS)
    return mixed_sensitivity_plant(handle_point_lpv(rho, design.constants), w_s, w_ks)


def discrete_plant(design: UnicycleDesign, theta: float) -> GeneralizedPlant:
    """The S/KS generalized plant of (3.11) for section 4.4's agents with the weights (4.23), frozen at theta = v_t."""
    sample_time = design.sample_time_s
    w_t = first_order_filter(design.w_t, N_OUTPUTS, sample_time)
    w_ut = first_order_filter(design.w_ut, N_INPUTS, sample_time)
    return mixed_sensitivity_plant(handle_point_lpv_discrete(theta, design.dt_constants, sample_time), w_t, w_ut)


def synthesize_continuous(
    design: UnicycleDesign, grid_points: int | None = None, solver: str = DEFAULT_SOLVER
) -> ContinuousSynthesis:
    """The gridded LPV S/KS design of section 3.1.2 (thesis gamma 0.8455) on the design file's grid or `grid_points`."""
    scheduling = scheduling_range(design)
    grid = scheduling.grid(grid_points or design.grid_points)
    return synthesize_gridded(
        lambda rho: continuous_plant(design, rho),
        scheduling,
        grid,
        PolynomialBasis(design.x_basis_degree),
        PolynomialBasis(design.y_basis_degree),
        gamma_backoff=design.gamma_backoff,
        solver=solver,
    )


def synthesize_discrete(design: UnicycleDesign, solver: str = DEFAULT_SOLVER) -> PolytopicSynthesis:
    """The polytopic discrete-time design of section 4.4 (thesis gamma_g 1.3079) at the two vertices of v_t."""
    scheduling = scheduling_range(design)
    plants = [discrete_plant(design, float(theta)) for theta in scheduling.vertices()]
    return synthesize_polytopic(plants, scheduling, solver=solver)


def closed_loop_peak_gains(design: UnicycleDesign, synthesis: ContinuousSynthesis, rhos: np.ndarray) -> np.ndarray:
    """(K,) the peak singular value of each frozen closed loop F_l(P(rho), K(rho)) over 1e-5..1e6 rad/s.

    A check on the constructed controller: these must stay below the gamma it was built for.
    The frozen loops keep the near-integrator of W_s (pole 1e-4 rad/s) and the 1e4 rad/s pole of
    W_ks, a spread the bounded-real LMI of one frozen loop does not solve reliably, so the check
    sweeps frequency instead.
    """
    omega = np.logspace(-5, 6, 3000)
    gains = []
    for rho in rhos:
        plant = continuous_plant(design, float(rho))
        loop = lower_feedback(plant.as_state_space(), synthesis.controller.frozen(float(rho)), plant.n_measurements, plant.n_controls)
        gains.append(loop.peak_gain(omega) if loop.is_stable() else np.inf)
    return np.array(gains)
