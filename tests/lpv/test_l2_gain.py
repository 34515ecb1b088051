"""Specification of the bounded-real-lemma gains: they equal the analytic H-infinity norms of simple systems."""

import numpy as np
import pytest
from scipy.signal import cont2discrete

from cfswarm.lpv.errors import LmiInfeasibleError
from cfswarm.lpv.l2_gain import gridded_lpv_l2_gain, lti_l2_gain, polytopic_lpv_l2_gain
from cfswarm.lpv.scheduling import PolynomialBasis, SchedulingRange
from cfswarm.lpv.state_space import StateSpace


def resonant(natural_frequency: float, damping: float) -> StateSpace:
    w, z = natural_frequency, damping
    return StateSpace(np.array([[0.0, 1.0], [-w * w, -2 * z * w]]), np.array([[0.0], [w * w]]), np.array([[1.0, 0.0]]), np.zeros((1, 1)))


def test_gain_of_a_first_order_lag_is_its_dc_gain():
    lag = StateSpace(np.array([[-2.0]]), np.array([[1.0]]), np.array([[3.0]]), np.zeros((1, 1)))
    assert lti_l2_gain(lag).gamma == pytest.approx(1.5, rel=1e-4)


def test_gain_of_a_resonant_second_order_system_is_its_resonance_peak():
    damping = 0.1
    peak = 1.0 / (2 * damping * np.sqrt(1 - damping**2))
    assert lti_l2_gain(resonant(2.0, damping)).gamma == pytest.approx(peak, rel=1e-4)


def test_gain_of_a_mimo_system_with_feedthrough_is_its_largest_singular_value_peak():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(4)
    system = StateSpace(A, rng.normal(size=(4, 2)), rng.normal(size=(3, 4)), rng.normal(size=(3, 2)))
    sweep = system.peak_gain(np.concatenate([[0.0], np.logspace(-3, 3, 20000)]))
    assert lti_l2_gain(system).gamma == pytest.approx(sweep, rel=1e-3)


def test_gain_of_a_discrete_system_is_its_peak_on_the_unit_circle():
    sample_time = 0.05
    s = resonant(2.0, 0.1)
    A, B, C, D, _ = cont2discrete((s.A, s.B, s.C, s.D), sample_time)
    system = StateSpace(A, B, C, D, sample_time)
    sweep = system.peak_gain(np.linspace(0.0, np.pi / sample_time, 200001))
    assert lti_l2_gain(system).gamma == pytest.approx(sweep, rel=1e-4)


def test_an_unstable_system_has_no_finite_gain():
    unstable = StateSpace(np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)))
    with pytest.raises(LmiInfeasibleError, match="infeasible"):
        lti_l2_gain(unstable)


def test_gridded_gain_of_a_parameter_independent_system_is_its_lti_gain():
    scheduling = SchedulingRange("rho", -1.0, 1.0, rate_bound=1.0)
    grid = scheduling.grid(3)
    system = resonant(2.0, 0.3)
    gain = gridded_lpv_l2_gain([system] * grid.size, grid, scheduling, PolynomialBasis(1))
    assert gain.gamma == pytest.approx(lti_l2_gain(system).gamma, rel=1e-3)


def test_gridded_gain_bounds_every_frozen_gain():
    scheduling = SchedulingRange("rho", 0.2, 0.6, rate_bound=0.5)
    grid = scheduling.grid(4)
    systems = [resonant(2.0, damping) for damping in grid]
    gain = gridded_lpv_l2_gain(systems, grid, scheduling, PolynomialBasis(2))
    frozen = max(lti_l2_gain(system).gamma for system in systems)
    assert gain.gamma >= frozen * (1 - 1e-4)


def test_polytopic_gain_bounds_both_vertex_gains():
    sample_time = 0.05
    vertices = []
    for damping in (0.2, 0.6):
        s = resonant(2.0, damping)
        A, B, C, D, _ = cont2discrete((s.A, s.B, s.C, s.D), sample_time)
        vertices.append(StateSpace(A, B, C, D, sample_time))
    gain = polytopic_lpv_l2_gain(vertices)
    assert gain.gamma >= max(lti_l2_gain(v).gamma for v in vertices) * (1 - 1e-4)
