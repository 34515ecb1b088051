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
            schedule.append(loop.tangential_velocities())
    return np.array(errors), np.array(schedule)


def test_unicycles_track_circles_in_both_directions_and_a_straight_line(design):
    speeds = np.array([0.5, 0.5, 0.5, 0.5, 0.5])
    radii = np.array([-0.7, -1.5, 1e6, 1.5, 0.7])  # v_t = d speed / radius: -0.36 .. 0.36 m/s
    errors, schedule = run_circles(design, speeds, radii)
    assert np.all(errors < 0.06)
    assert schedule.min() < -0.3 and schedule.max() > 0.3


def test_unicycles_follow_lines_at_every_speed_up_to_the_thesis_maximum_without_oscillating(design):
    # Thesis 3.1.2 tracks up to 1.25 m/s; scheduled directly on v_t the loop oscillated from 0.8 m/s.
    speeds = np.array([0.3, 0.7, 0.8, 1.0, 1.25])
    n = speeds.size
    loop = UnicycleTrackingLoop(
        load_controller(), design.constants, UnicycleTrackingLoop.states_with_handle_at(np.zeros((n, 2)), np.zeros(n), design.constants), STEP
    )
    speed, error, schedule_rate = [], [], []
    for k in range(int(40.0 / STEP)):
        t = (k + 1) * STEP
        wiggle = 0.02 * np.sin(0.5 * t) if t < 10.0 else 0.0  # a lateral disturbance early on
        reference = np.column_stack([speeds * t, np.full(n, wiggle)])
        before = loop.schedule.copy()
        loop.step(reference, np.ones(n, dtype=bool))
        schedule_rate.append(np.abs(loop.schedule - before) / STEP)
        if t > 25.0:
            speed.append(np.linalg.norm(loop.handle_velocities(), axis=1))
            error.append(np.linalg.norm(reference - loop.handle_positions(), axis=1))
    speed = np.array(speed)
    np.testing.assert_allclose(speed.mean(axis=0), speeds, rtol=0.01)
    assert np.all(speed.std(axis=0) < 0.01)
    assert np.max(error) < 0.03
    assert np.max(schedule_rate) <= design.rate_bound * (1 + 1e-9)


def test_feedforward_of_the_reference_motion_removes_the_lag_behind_a_weaving_reference(design):
    # Forward at 0.7 m/s weaving 0.1 m sideways at 2.5 rad/s, the pace of the flocking filter's corrections.
    n, speed, weave, amplitude = 1, 0.7, 2.5, 0.1
    moving = UnicycleTrackingLoop.states_with_handle_at(np.zeros((n, 2)), np.zeros(n), design.constants)
    moving[:, 3] = speed  # already driving along +x
    loops = {feedforward: UnicycleTrackingLoop(load_controller(), design.constants, moving, STEP) for feedforward in (True, False)}
    lag = {True: [], False: []}
    for k in range(int(30.0 / STEP)):
        t = k * STEP
        reference = np.array([[speed * t, amplitude * (1.0 - np.cos(weave * t))]])
        velocity = np.array([[speed, amplitude * weave * np.sin(weave * t)]])
        acceleration = np.array([[0.0, amplitude * weave**2 * np.cos(weave * t)]])
        loops[True].step(reference, np.ones(n, dtype=bool), velocity, acceleration)
        loops[False].step(reference, np.ones(n, dtype=bool))
        if t > 20.0:
            for feedforward, loop in loops.items():
                lag[feedforward].append(np.linalg.norm(reference + STEP * velocity - loop.handle_positions()))
    assert max(lag[True]) < 0.01
    assert max(lag[True]) < 0.1 * max(lag[False])


def test_unicycles_reach_references_all_around_them_turning_beyond_the_scheduling_range(design):
    angles = np.linspace(0.0, 2 * np.pi, 8, endpoint=False)
    references = np.column_stack([np.cos(angles), np.sin(angles)])
    loop = UnicycleTrackingLoop(
        load_controller(), design.constants, UnicycleTrackingLoop.states_with_handle_at(np.zeros((8, 2)), np.zeros(8), design.constants), STEP
    )
    largest_rate = np.zeros(8)
    for _ in range(int(20.0 / STEP)):
        loop.step(references, np.ones(8, dtype=bool))
        largest_rate = np.maximum(largest_rate, np.abs(loop.tangential_velocities()))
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
