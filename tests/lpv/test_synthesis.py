"""Specification of the LMI syntheses: the thesis's gammas within stated tolerances and stabilising controllers."""

import dataclasses

import numpy as np
import pytest

from cfswarm.lpv.parameters import load_unicycle_design
from cfswarm.lpv.state_space import lower_feedback
from cfswarm.lpv.synthesis_dt import synthesize_polytopic
from cfswarm.lpv.unicycle_design import (
    closed_loop_peak_gains,
    discrete_plant,
    scheduling_range,
    synthesize_continuous,
    synthesize_discrete,
)

# The thesis does not give m, I_z, d, the rate bound or T_s; with the values assumed in
# firmware_params/lpv/unicycle.yaml the continuous-time design with both Lyapunov blocks
# parameter dependent (the thesis's set-up) lands within 1 % of 0.8455, and the rate-free
# design the SIL flies (X constant) within 3 %.
# Section 4.4 states no handle distance for its unicycles; the design file calibrates it on the
# thesis's gamma_g (0.125 m), so the DT check is agreement by construction within DT_TOLERANCE.
# With the CT example's constants (d = 0.5 m) Algorithm 1 reaches only DT_VALUE_AT_CT_CONSTANTS.
CT_TOLERANCE = 0.03
DT_TOLERANCE = 0.01
DT_VALUE_AT_CT_CONSTANTS = 0.255  # README, LPV agents


@pytest.fixture(scope="module")
def design():
    return load_unicycle_design()


@pytest.fixture(scope="module")
def continuous(design):
    return synthesize_continuous(design, grid_points=3)


@pytest.fixture(scope="module")
def rate_dependent(design):
    """Both Lyapunov blocks parameter dependent, as in Theorem 2.1 with (2.16)-(2.17)."""
    return synthesize_continuous(dataclasses.replace(design, x_basis_degree=2, y_basis_degree=2), grid_points=3)


@pytest.fixture(scope="module")
def discrete(design):
    return synthesize_discrete(design)


def test_continuous_gamma_is_within_three_percent_of_the_thesis(design, continuous):
    assert continuous.gamma == pytest.approx(design.ct_thesis_gamma, rel=CT_TOLERANCE)


def test_continuous_gamma_with_both_lyapunov_blocks_parameter_dependent_is_within_one_percent(design, rate_dependent):
    assert rate_dependent.gamma == pytest.approx(design.ct_thesis_gamma, rel=0.01)
    assert rate_dependent.controller.needs_rate  # like M(rho, rho_dot) in (2.16)


def test_continuous_gamma_is_above_the_bound_set_by_the_weights_at_high_frequency(design, continuous):
    # S -> I at high frequency, where |W_s| -> 0.8: no controller can do better.
    assert continuous.gamma > design.w_s.numerator[0]


def test_every_frozen_continuous_loop_is_stable_and_below_its_design_gamma(design, continuous):
    gains = closed_loop_peak_gains(design, continuous, np.linspace(design.rho_min, design.rho_max, 7))
    assert np.all(np.isfinite(gains))
    assert np.all(gains <= continuous.controller.gamma * (1 + 1e-3))


def test_controller_with_constant_x_needs_no_rate_measurement(continuous):
    assert not continuous.controller.needs_rate


def test_discrete_vertex_controllers_stabilise_every_frozen_parameter(design, discrete):
    omega = np.linspace(0.0, np.pi / design.sample_time_s, 4001)
    for theta in np.linspace(design.rho_min, design.rho_max, 5):
        plant = discrete_plant(design, float(theta))
        loop = lower_feedback(plant.as_state_space(), discrete.controller.frozen(float(theta)), 2, 2)
        assert loop.is_stable()
        assert loop.peak_gain(omega) <= discrete.gamma * (1 + 1e-3)


def test_discrete_gamma_matches_the_thesis_with_the_calibrated_handle_distance(design, discrete):
    assert discrete.gamma == pytest.approx(design.dt_thesis_gamma, rel=DT_TOLERANCE)


def test_discrete_polytopic_gamma_is_no_better_than_the_best_lti_design_at_either_vertex(design, discrete):
    scheduling = scheduling_range(design)
    for theta in scheduling.vertices():
        frozen = synthesize_polytopic([discrete_plant(design, float(theta))], scheduling)
        assert frozen.gamma <= discrete.gamma * (1 + 1e-3)


def test_discrete_gamma_with_the_continuous_examples_constants_is_the_documented_value(design):
    longer = synthesize_discrete(dataclasses.replace(design, dt_constants=design.constants))
    assert longer.gamma == pytest.approx(DT_VALUE_AT_CT_CONSTANTS, rel=0.03)


def test_the_cached_controller_matches_the_design_file(design):
    from cfswarm.lpv.controller_cache import DEFAULT_CONTROLLER_FILE, design_digest
    from cfswarm.lpv.parameters import DEFAULT_UNICYCLE_FILE

    with np.load(DEFAULT_CONTROLLER_FILE) as data:
        assert str(data["design_digest"]) == design_digest(DEFAULT_UNICYCLE_FILE)
        assert data["grid"].size == design.grid_points
