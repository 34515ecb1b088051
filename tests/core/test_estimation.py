"""Algorithms 2 and 3: least-squares gradient and Hessian from neighbours' measurements."""

import numpy as np

from cfswarm.estimation import estimate_field
from cfswarm.fields import QuadraticField
from cfswarm.graph import neighbour_pairs

FIELD = QuadraticField(np.array([2.0, 1.5, 1.0]), np.array([1.0, 2.0, 0.5]))


def all_pairs(n):
    i, j = np.triu_indices(n, 1)
    return np.stack([i, j], 1)


def test_gradient_and_hessian_are_exact_on_a_quadratic_field_in_2d():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 4, size=(7, 2))
    field2 = QuadraticField(np.array([2.0, 1.5]), np.array([1.0, 2.0]))
    est = estimate_field(x, field2.value(x), all_pairs(7), hessian=True)
    assert est.hessian_ok.all()
    np.testing.assert_allclose(est.gradient, field2.gradient(x), atol=1e-8)
    np.testing.assert_allclose(est.hessian, field2.hessian(x), atol=1e-8)


def test_gradient_and_hessian_are_exact_on_a_quadratic_field_in_3d():
    rng = np.random.default_rng(4)
    x = rng.uniform(0, 3, size=(12, 3))
    est = estimate_field(x, FIELD.value(x), all_pairs(12), hessian=True)
    assert est.hessian_ok.all()
    np.testing.assert_allclose(est.gradient, FIELD.gradient(x), atol=1e-7)
    np.testing.assert_allclose(est.hessian, FIELD.hessian(x), atol=1e-7)


def test_gradient_only_fit_is_exact_on_a_linear_field():
    rng = np.random.default_rng(5)
    x = rng.uniform(0, 3, size=(4, 3))
    slope = np.array([0.3, -1.2, 2.0])
    est = estimate_field(x, x @ slope + 4.0, all_pairs(4), hessian=False)
    assert est.gradient_ok.all()
    np.testing.assert_allclose(est.gradient, np.tile(slope, (4, 1)), atol=1e-10)
    np.testing.assert_array_equal(est.hessian, np.broadcast_to(np.eye(3), (4, 3, 3)))


def test_collinear_neighbourhood_falls_back_to_zero_gradient_never_nan():
    x = np.column_stack([np.linspace(0, 2, 5), np.linspace(0, 1, 5)])  # all on one line
    est = estimate_field(x, np.arange(5.0), all_pairs(5), hessian=True)
    assert not est.gradient_ok.any()
    assert np.isfinite(est.gradient).all() and np.isfinite(est.hessian).all()
    np.testing.assert_array_equal(est.gradient, 0.0)
    np.testing.assert_array_equal(est.hessian, 0.0)  # Theta_i = 0, Algorithm 2 step 2
    without = estimate_field(x, np.arange(5.0), all_pairs(5), hessian=False)
    np.testing.assert_array_equal(without.hessian, np.broadcast_to(np.eye(2), (5, 2, 2)))  # the stand-in of 5.4


def test_too_few_neighbours_for_the_hessian_falls_back_to_the_gradient_fit():
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.2]])
    est = estimate_field(x, x @ np.array([1.0, 2.0]), all_pairs(4), hessian=True)
    assert not est.hessian_ok.any() and est.gradient_ok.all()
    np.testing.assert_allclose(est.gradient, [[1.0, 2.0]] * 4, atol=1e-10)
    np.testing.assert_array_equal(est.hessian, 0.0)  # no identity curvature fed to the level-monitoring law


def test_isolated_agent_gets_the_fallback_while_the_others_estimate():
    x = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 0.5], [10.0, 10.0]])
    pairs = neighbour_pairs(x, 1.0)
    est = estimate_field(x, x @ np.array([1.0, -1.0]), pairs, hessian=False)
    np.testing.assert_array_equal(est.gradient_ok, [True, True, True, False])
    np.testing.assert_array_equal(est.gradient[3], 0.0)


def test_own_samples_make_three_agents_fit_their_own_local_gradient_not_one_shared_plane():
    from cfswarm.estimation import FieldEstimate, FitOptions, FitPoints, empty_estimate, estimate_into
    from cfswarm.flocking_filter import OwnMemory, with_own_samples

    def psi(q):
        return (q[:, 0] - 2.0) ** 2 + 2.0 * (q[:, 1] - 1.5) ** 2

    def true_gradient(q):
        return np.column_stack([2.0 * (q[:, 0] - 2.0), 4.0 * (q[:, 1] - 1.5)])

    x = np.array([[3.1, 2.0], [1.05, 2.4], [2.65, 1.22]])
    pairs = np.array([[0, 1], [0, 2], [1, 2]])
    memory = OwnMemory(3, 2, 4, 4.0)
    index = np.arange(3)
    heading = np.array([[-0.7, -0.3], [0.6, -0.5], [-0.4, 0.2]])  # each agent's own track, 0.1 m apart
    for k in range(4, 0, -1):
        earlier = x - 0.1 * k * heading
        memory.remember(float(4 - k), earlier, psi(earlier), index)
    points = with_own_samples(FitPoints(x, psi(x), pairs), memory.positions, memory.psi, index)
    assert points.pairs.shape == (3 + 12, 2) and points.positions.shape == (15, 2)

    def fit(points, local):
        out = empty_estimate(points.positions.shape[0], 2)
        estimate_into(points, FitOptions(False, 2, 5, local, 0.0), empty_estimate(0, 2), out)
        return out.gradient[:3]

    shared = fit(FitPoints(x, psi(x), pairs), False)
    np.testing.assert_allclose(shared, np.repeat(shared[:1], 3, axis=0))  # one plane for all three
    local = fit(points, True)
    assert np.linalg.norm(local - local[:1], axis=1).max() > 1.0  # no longer one plane
    truth = true_gradient(x)
    along = heading / np.linalg.norm(heading, axis=1, keepdims=True)
    # each agent now reads the slope along its own track where it is (the cross-track slope still comes
    # from its far neighbours): within 0.5 of the truth, where the shared plane is off by more
    own_error = np.abs(np.sum((local - truth) * along, axis=1))
    shared_error = np.abs(np.sum((shared - truth) * along, axis=1))
    assert np.all(own_error < 0.5) and np.all(own_error < shared_error)


def test_on_a_level_curve_the_previous_estimate_keeps_the_slope_across_it_that_the_readings_cannot_show():
    from cfswarm.estimation import FieldEstimate, FitOptions, FitPoints, empty_estimate, estimate_into
    from cfswarm.flocking_filter import OwnMemory, with_own_samples

    def on_curve(angle):  # Psi = (qx - 2)^2 + 2 (qy - 1.5)^2 = 1
        return np.column_stack([2.0 + np.cos(angle), 1.5 + np.sin(angle) / np.sqrt(2.0)])

    angles = np.array([0.3, 2.4, 4.5])  # three drones spread around the ellipse, moving counter-clockwise
    x = on_curve(angles)
    pairs = np.array([[0, 1], [0, 2], [1, 2]])
    memory = OwnMemory(3, 2, 4, 4.0)
    for k in range(4, 0, -1):
        memory.remember(float(4 - k), on_curve(angles - 0.15 * k), np.ones(3), np.arange(3))
    points = with_own_samples(FitPoints(x, np.ones(3), pairs), memory.positions, memory.psi, np.arange(3))
    truth = np.column_stack([2.0 * (x[:, 0] - 2.0), 4.0 * (x[:, 1] - 1.5)])
    hessian_truth = np.repeat(np.diag([2.0, 4.0])[None], 3, axis=0)

    def fit(prior_gradient, prior_ok, weight):
        out = empty_estimate(points.positions.shape[0], 2)
        estimate_into(points, FitOptions(True, 2, 5, True, weight), FieldEstimate(prior_gradient, hessian_truth,
                      prior_ok, prior_ok), out)
        return out.gradient[:3], out.hessian_ok[:3]

    _, fitted = fit(np.zeros((3, 2)), np.zeros(3, dtype=bool), 0.0)
    assert not fitted.any()  # every reading is 1: the quadratic fit is singular, the thesis's fit falls back
    rotated = np.column_stack([truth[:, 0] - 0.3 * truth[:, 1], truth[:, 1] + 0.3 * truth[:, 0]])  # 17 degrees off
    first, fitted = fit(0.8 * rotated, np.ones(3, dtype=bool), 1.0)
    assert fitted.all()
    gradient = first
    for _ in range(20):  # one second of ticks at 20 Hz on the same readings
        gradient, _ = fit(gradient, np.ones(3, dtype=bool), 1.0)

    def cosine(g):
        return np.sum(g * truth, axis=1) / np.linalg.norm(g, axis=1) / np.linalg.norm(truth, axis=1)

    assert np.all(cosine(first) > cosine(rotated))  # each tick the readings turn the prior towards the normal
    assert np.all(cosine(gradient) > 0.999)
    assert np.all(np.linalg.norm(gradient, axis=1) > 0.5 * np.linalg.norm(truth, axis=1))  # and keep its size
