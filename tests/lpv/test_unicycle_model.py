"""Specification of the unicycle's quasi-LPV models (3.10), (3.11), (B.5) and of the scheduling helpers."""

import numpy as np
import pytest

from cfswarm.lpv.parameters import UnicycleConstants, load_unicycle_design
from cfswarm.lpv.scheduling import PolynomialBasis, SchedulingRange
from cfswarm.lpv.unicycle_model import (
    handle_point,
    handle_point_lpv,
    handle_point_lpv_3d,
    handle_point_lpv_discrete,
    handle_point_velocity,
    rotation_to_body,
    unicycle_derivative,
)

CONSTANTS = UnicycleConstants(mass_kg=1.3, yaw_inertia_kg_m2=0.07, handle_distance_m=0.4)


def rotated_handle_state(state: np.ndarray) -> np.ndarray:
    """[q~x_d, q~y_d, v_n, v_t] of (3.10) from nonlinear states (N, 5)."""
    rotated = np.einsum("kij,kj->ki", rotation_to_body(state[:, 2]), handle_point(state, CONSTANTS))
    return np.column_stack([rotated, state[:, 3], CONSTANTS.handle_distance_m * state[:, 4]])


def test_quasi_lpv_model_reproduces_the_nonlinear_unicycle_exactly():
    rng = np.random.default_rng(0)
    state = rng.normal(size=(6, 5))
    inputs = rng.normal(size=(6, 2))
    step = 1e-6
    derivative = unicycle_derivative(state, inputs, CONSTANTS)
    numeric = (rotated_handle_state(state + step * derivative) - rotated_handle_state(state - step * derivative)) / (2 * step)
    for k in range(state.shape[0]):
        lpv_state = rotated_handle_state(state[k : k + 1])[0]
        model = handle_point_lpv(lpv_state[3], CONSTANTS)
        assert model.A @ lpv_state + model.B @ inputs[k] == pytest.approx(numeric[k], abs=1e-6)


def test_discrete_model_is_one_euler_step_of_the_continuous_model():
    continuous = handle_point_lpv(0.7, CONSTANTS)
    discrete = handle_point_lpv_discrete(0.7, CONSTANTS, sample_time=0.02)
    x, u = np.array([1.0, -2.0, 0.3, 0.7]), np.array([0.5, -0.1])
    assert discrete.A @ x + discrete.B @ u == pytest.approx(x + 0.02 * (continuous.A @ x + continuous.B @ u))


def test_three_dimensional_model_reduces_to_the_planar_one_without_pitch_or_climb():
    planar = handle_point_lpv(0.6, CONSTANTS)
    spatial = handle_point_lpv_3d(0.6, 0.0, 0.0, CONSTANTS)
    planar_rows = [0, 1, 3, 4]
    assert spatial.A[np.ix_(planar_rows, planar_rows)] == pytest.approx(planar.A)


def test_handle_point_velocity_is_the_derivative_of_the_handle_point():
    rng = np.random.default_rng(1)
    state = rng.normal(size=(4, 5))
    step = 1e-6
    derivative = unicycle_derivative(state, np.zeros((4, 2)), CONSTANTS)
    numeric = (handle_point(state + step * derivative, CONSTANTS) - handle_point(state - step * derivative, CONSTANTS)) / (2 * step)
    assert handle_point_velocity(state, CONSTANTS) == pytest.approx(numeric, abs=1e-6)


def test_interpolation_weights_pick_grid_points_and_blend_between_them():
    scheduling = SchedulingRange("v_t", -1.0, 1.0)
    grid = scheduling.grid(5)
    weights = scheduling.interpolation_weights(grid, np.array([-1.0, 0.25, 2.0]))
    assert weights[0] == pytest.approx([1, 0, 0, 0, 0])
    assert weights[1] == pytest.approx([0, 0, 0.5, 0.5, 0])
    assert weights[2] == pytest.approx([0, 0, 0, 0, 1])


def test_convex_coordinates_rebuild_the_parameter_from_the_vertices():
    scheduling = SchedulingRange("v_t", -1.0, 1.0)
    rho = np.array([-1.0, -0.2, 0.9])
    assert scheduling.convex_coordinates(rho) @ scheduling.vertices() == pytest.approx(rho)


def test_admissible_schedule_stays_in_range_under_the_rate_bound_and_settles_on_the_measurement():
    scheduling = SchedulingRange("v_t", -1.0, 1.0, rate_bound=2.0)
    rng = np.random.default_rng(0)
    schedule, dt = np.zeros(50), 0.01
    for _ in range(300):
        measured = rng.uniform(-3.0, 3.0, 50)  # far outside the range and jumping every step
        following = scheduling.admissible_step(schedule, measured, dt)
        assert np.all(np.abs(following - schedule) <= 2.0 * dt + 1e-12)
        assert np.all((following >= -1.0) & (following <= 1.0))
        schedule = following
    for _ in range(2000):
        schedule = scheduling.admissible_step(schedule, np.full(50, 0.3), dt)
    assert schedule == pytest.approx(np.full(50, 0.3))


def test_basis_derivatives_are_the_derivatives_of_the_basis():
    basis = PolynomialBasis(3)
    assert basis.derivatives(0.5) == pytest.approx((basis.values(0.5 + 1e-6) - basis.values(0.5 - 1e-6)) / 2e-6)


def test_design_file_keeps_the_thesis_scheduling_range_and_weights():
    design = load_unicycle_design()
    assert (design.rho_min, design.rho_max) == (-1.0, 1.0)
    assert design.w_s.numerator == (0.8, 0.1) and design.w_s.denominator == (1.0, 1e-4)
    assert design.w_ks.numerator == (0.7, 10.0) and design.w_ks.denominator == (1.0, 1e4)
