"""Specifications of the flocking primitives (5.4)-(5.7)."""

import numpy as np
import pytest

from cfswarm.flocking import PairPotential, bump, sigma_gradient, sigma_norm


def test_sigma_norm_gradient_equals_finite_differences():
    rng = np.random.default_rng(0)
    z = rng.normal(size=(20, 3))
    step = 1e-6
    numeric = np.stack([(sigma_norm(z + step * e, 0.1) - sigma_norm(z - step * e, 0.1)) / (2 * step) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(sigma_gradient(z, 0.1), numeric, rtol=1e-6, atol=1e-8)


def test_sigma_norm_is_zero_at_the_origin_and_grows_like_the_norm():
    assert sigma_norm(np.zeros((1, 2)), 0.1)[0] == 0.0
    far = sigma_norm(np.array([[1000.0, 0.0]]), 0.1)[0]
    assert far == pytest.approx(1000.0 / np.sqrt(0.1), rel=0.01)


def test_bump_is_one_below_h_zero_above_one_and_half_in_the_middle():
    h = 0.2
    np.testing.assert_array_equal(bump(np.array([0.0, 0.1, 0.19]), h), 1.0)
    np.testing.assert_array_equal(bump(np.array([1.01, 2.0]), h), 0.0)
    assert bump(np.array([(1 + h) / 2]), h)[0] == pytest.approx(0.5)


def test_bump_is_continuous_at_h_and_at_one():
    h = 0.3
    for point in (h, 1.0):
        left, right = bump(np.array([point - 1e-9, point + 1e-9]), h)
        assert left == pytest.approx(right, abs=1e-6)


def potential(d=0.6, r=0.72, a=10.0, b=10.0):
    return PairPotential(d=d, r=r, epsilon=0.1, h=0.2, a=a, b=b)


@pytest.mark.parametrize("a,b", [(10.0, 10.0), (5.0, 20.0)])
def test_pairwise_force_vanishes_at_the_desired_spacing(a, b):
    force = potential(a=a, b=b).force(np.array([[0.6, 0.0, 0.0]]))
    np.testing.assert_allclose(force, 0.0, atol=1e-12)


def test_pairwise_force_repels_below_d_and_attracts_between_d_and_r():
    pot = potential()
    close = pot.force(np.array([[0.3, 0.0]]))[0, 0]  # neighbour at +x: a force towards -x repels
    apart = pot.force(np.array([[0.68, 0.0]]))[0, 0]
    assert close < 0.0 < apart


def test_pairwise_force_is_cut_off_beyond_r():
    np.testing.assert_array_equal(potential().force(np.array([[0.73, 0.0], [5.0, 1.0]])), 0.0)


def test_potential_is_purely_repulsive_when_d_equals_r():
    pot = potential(d=0.72, r=0.72)
    s = np.linspace(0.001, pot.r_sigma, 400)
    assert np.all(pot.action(s) <= 0.0)
    values = pot.potential(s)
    assert np.all(np.diff(values) <= 1e-12)  # decreasing all the way to r: repulsion only


def test_attractive_repulsive_potential_has_its_minimum_at_d():
    pot = potential()
    s = np.linspace(0.01, pot.r_sigma, 2000)
    assert s[np.argmin(pot.potential(s))] == pytest.approx(pot.d_sigma, abs=2e-3)


def test_compiled_interaction_sums_the_numpy_force_and_alignment_per_agent():
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 1.5, (12, 2))
    v = rng.normal(0.0, 0.3, (12, 2))
    pot = potential(a=5.0, b=20.0)
    i, j = np.triu_indices(12, k=1)
    pairs = np.stack([i, j], axis=1)
    diff = x[j] - x[i]
    weights = pot.adjacency(diff)
    term = pot.force(diff) + weights[:, None] * (v[j] - v[i])
    expected = np.zeros_like(x)
    np.add.at(expected, i, term)
    np.add.at(expected, j, -term)
    u, compiled_weights = pot.interaction(x, v, pairs)
    assert np.count_nonzero(weights) and np.count_nonzero(weights == 0.0)  # both sides of the cut-off r
    np.testing.assert_allclose(compiled_weights, weights, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(u, expected, rtol=1e-10, atol=1e-12)
