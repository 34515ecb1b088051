"""Velocity matching in level monitoring acts on each agent's velocity relative to its own p_ref of (5.21)."""

import numpy as np

from cfswarm.flocking import PairPotential
from cfswarm.navigation import LEVEL_MONITORING, SOURCE_SEEKING, MissionLaw, circulation_frame

ALPHA = 0.4
MONITORING = MissionLaw(LEVEL_MONITORING, 0.15, 0.6, 1.0, ALPHA).gains


def circling(n):
    """n agents evenly round the unit circle (a level curve of |q|^2), each moving counter-clockwise at ALPHA."""
    angle = 2.0 * np.pi * np.arange(n) / n
    x = np.column_stack([np.cos(angle), np.sin(angle)])
    gradient = 2.0 * x
    velocity = ALPHA * np.column_stack([-np.sin(angle), np.cos(angle)])
    return x, gradient, velocity


def test_agents_circling_at_alpha_have_nothing_to_match():
    _, gradient, velocity = circling(3)
    np.testing.assert_allclose(circulation_frame(MONITORING, gradient, velocity), 0.0, atol=1e-15)


def test_the_alignment_term_no_longer_brakes_agents_spread_round_a_curve():
    x, gradient, velocity = circling(3)
    pot = PairPotential(2.0, 2.0, 0.1, 0.05, 1.0, 1.0)  # purely repulsive: the matching term alone is compared
    pairs = np.array([[0, 1], [0, 2], [1, 2]])
    braked, _ = pot.interaction(x, velocity, pairs)
    relative, _ = pot.interaction(x, circulation_frame(MONITORING, gradient, velocity), pairs)
    assert np.all(np.sum(braked * velocity, axis=1) < 0.0)  # plain (5.3) pulls each against its motion
    np.testing.assert_allclose(np.sum(relative * velocity, axis=1), 0.0, atol=1e-12)  # matching in the frame: none


def test_a_deviation_from_p_ref_is_still_matched_and_other_missions_keep_their_velocities():
    _, gradient, velocity = circling(3)
    velocity[0] += [0.1, -0.2]
    np.testing.assert_allclose(circulation_frame(MONITORING, gradient, velocity)[0], [0.1, -0.2], atol=1e-15)
    source = MissionLaw(SOURCE_SEEKING, 0.1, 0.5).gains
    np.testing.assert_array_equal(circulation_frame(source, gradient, velocity), velocity)


def test_where_the_gradient_vanishes_the_velocity_is_matched_as_it_is():
    velocity = np.array([[0.3, -0.1], [0.0, 0.2]])
    frame = circulation_frame(MONITORING, np.zeros((2, 2)), velocity)
    np.testing.assert_array_equal(frame, velocity)
