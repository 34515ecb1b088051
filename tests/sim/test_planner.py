"""The planner's 7th-order segments: start where asked, end at rest on the goal, turn yaw the short way."""

from __future__ import annotations

import numpy as np

from sim.control_stack.planner import Segments


def _segment(start_vel=0.0, linear=False):
    segments = Segments(1, np.zeros((1, 3)))
    start = np.array([[0.0, 0.0, 0.0, np.radians(170.0)]])
    goal = np.array([[1.0, -2.0, 0.5, np.radians(-170.0)]])
    segments.plan(np.array([True]), 1.0, start, np.full((1, 4), start_vel), np.zeros((1, 4)), goal, 2.0, linear)
    return segments


def test_segment_starts_at_the_start_with_the_given_velocity():
    position, velocity, acceleration, finished = _segment(start_vel=0.3).evaluate(1.0)
    assert np.allclose(position[0, :3], 0.0) and np.allclose(velocity[0], 0.3) and not finished[0]


def test_segment_ends_at_rest_on_the_goal():
    position, velocity, acceleration, finished = _segment().evaluate(3.0)
    assert np.allclose(position[0, :3], [1.0, -2.0, 0.5])
    assert np.allclose(velocity, 0.0, atol=1e-9) and np.allclose(acceleration, 0.0, atol=1e-9) and finished[0]


def test_segment_is_smooth_with_zero_acceleration_at_both_ends():
    segments = _segment()
    _, _, start_acc, _ = segments.evaluate(1.0)
    _, _, late_acc, _ = segments.evaluate(3.0 - 1e-6)
    assert np.allclose(start_acc, 0.0) and np.allclose(late_acc, 0.0, atol=1e-4)


def test_yaw_turns_the_short_way_round():
    position, _, _, _ = _segment().evaluate(3.0)
    assert abs(np.degrees(position[0, 3]) - 190.0) < 1e-6


def test_linear_segment_moves_at_constant_velocity():
    segments = _segment(linear=True)
    _, v1, _, _ = segments.evaluate(1.5)
    _, v2, _, _ = segments.evaluate(2.5)
    assert np.allclose(v1, v2) and np.allclose(v1[0, :3], [0.5, -1.0, 0.25])
