"""Specification of the LPV-controlled nonlinear unicycle: it tracks references across the scheduling range."""

import numpy as np
import pytest

from cfswarm.lpv.controller_cache import load_controller
from cfswarm.lpv.parameters import load_unicycle_design
from cfswarm.lpv.unicycle_tracking import UnicycleTrackingLoop

STEP = 0.005


@pytest.fixture(scope="module")
def design():
    return load_unicycle_design()


def run_circles(design, speeds, radii, seconds=30.0):
    """Unicycles following circles (radius < 0: clockwise); returns tracking errors and v_t after 15 s."""
    n = speeds.size
    loop = UnicycleTrackingLoop(
        load_controller(), design.constants, UnicycleTrackingLoop.states_with_handle_at(np.zeros((n, 2)), np.zeros(n), design.constants), STEP
    )
    rate = speeds / radii
    errors, schedule = [], []
    for k in range(int(seconds / STEP)):
        t = (k + 1) * STEP
        reference = np.column_stack([radii * np.sin(rate * t), radii * (1.0 - np.cos(rate * t))])
        loop.step(reference, np.ones(n, dtype=bool))
        if t > 15.0:
            errors.append(np.linalg.norm(reference - loop.handle_positions(), axis=1))
            schedule.append(loop.scheduling())
    return np.array(errors), np.array(schedule)


def test_unicycles_track_circles_in_both_directions_and_a_straight_line(design):
    speeds = np.array([0.5, 0.5, 0.5, 0.5, 0.5])
    radii = np.array([-0.7, -1.5, 1e6, 1.5, 0.7])  # v_t = d speed / radius: -0.36 .. 0.36 m/s
    errors, schedule = run_circles(design, speeds, radii)
    assert np.all(errors < 0.06)
    assert schedule.min() < -0.3 and schedule.max() > 0.3


def test_unicycles_reach_references_all_around_them_turning_beyond_the_scheduling_range(design):
    angles = np.linspace(0.0, 2 * np.pi, 8, endpoint=False)
    references = np.column_stack([np.cos(angles), np.sin(angles)])
    loop = UnicycleTrackingLoop(
        load_controller(), design.constants, UnicycleTrackingLoop.states_with_handle_at(np.zeros((8, 2)), np.zeros(8), design.constants), STEP
    )
    largest_rate = np.zeros(8)
    for _ in range(int(20.0 / STEP)):
        loop.step(references, np.ones(8, dtype=bool))
        largest_rate = np.maximum(largest_rate, np.abs(loop.scheduling()))
    assert np.linalg.norm(loop.handle_positions() - references, axis=1).max() < 0.01
    assert largest_rate.max() > design.rho_max  # the turns leave [-1, 1]; the clipped schedule still converges


def test_a_unicycle_reaches_a_step_reference_from_rest_facing_away(design):
    loop = UnicycleTrackingLoop(
        load_controller(), design.constants, UnicycleTrackingLoop.states_with_handle_at(np.zeros((1, 2)), np.array([np.pi]), design.constants), STEP
    )
    for _ in range(int(20.0 / STEP)):
        loop.step(np.array([[1.0, 0.5]]), np.ones(1, dtype=bool))
    assert loop.handle_positions()[0] == pytest.approx([1.0, 0.5], abs=0.01)
    assert np.abs(loop.handle_velocities()).max() < 0.01


def test_inactive_unicycles_stay_at_rest(design):
    states = UnicycleTrackingLoop.states_with_handle_at(np.array([[2.0, 3.0]]), np.array([0.3]), design.constants)
    loop = UnicycleTrackingLoop(load_controller(), design.constants, states, STEP)
    for _ in range(100):
        loop.step(np.array([[5.0, 5.0]]), np.zeros(1, dtype=bool))
    assert loop.handle_positions()[0] == pytest.approx([2.0, 3.0])
