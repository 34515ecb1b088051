"""Propositions 5.1-5.3: the gamma-agent laws reach the source, the level set, and move along it."""

import numpy as np
import pytest

from cfswarm.fields import GaussianField, QuadraticField
from cfswarm.navigation import LEVEL_MONITORING, LEVEL_TRACKING, SOURCE_SEEKING, MissionLaw

QUADRATIC = QuadraticField(np.array([2.0, 1.5]), np.array([1.0, 2.0]))
GAUSSIAN = GaussianField(np.array([50.0, 50.0]), np.array([0.1, 0.1]) / 400.0, 10.0)


def fly_gamma(law, field, start, seconds, dt=0.01, sign=1.0):
    """Integrate one gamma-agent (5.8) on the signed field with its true gradient and Hessian."""
    q = np.array([start], dtype=float)
    p = np.zeros((1, 2))
    speeds = []
    for _ in range(int(seconds / dt)):
        u = law.acceleration(sign * field.value(q), sign * field.gradient(q), sign * field.hessian(q), p)
        p = p + dt * u
        q = q + dt * p
        speeds.append(np.linalg.norm(p))
    return q[0], p[0], np.array(speeds)


@pytest.mark.parametrize("start", [[0.2, 0.2], [3.8, 2.8], [0.5, 2.9], [3.5, 0.1]])
def test_source_seeking_reaches_the_minimum_of_a_quadratic_field(start):
    q, p, _ = fly_gamma(MissionLaw(SOURCE_SEEKING, mu=1.0, beta=1.0), QUADRATIC, start, 30.0)
    np.testing.assert_allclose(q, [2.0, 1.5], atol=1e-3)
    assert np.linalg.norm(p) < 1e-3


@pytest.mark.parametrize("start", [[20.0, 30.0], [80.0, 75.0], [45.0, 90.0]])
def test_source_seeking_reaches_the_peak_of_a_gaussian_field(start):
    law = MissionLaw(SOURCE_SEEKING, mu=20.0, beta=300.0)  # beta * Hessian of order 1: well damped
    q, _, _ = fly_gamma(law, GAUSSIAN, start, 300.0, dt=0.05, sign=-1.0)
    np.testing.assert_allclose(q, [50.0, 50.0], atol=0.5)


@pytest.mark.parametrize("start", [[0.2, 0.2], [3.8, 2.8], [2.1, 1.6]])
def test_level_tracking_reaches_the_level_set(start):
    law = MissionLaw(LEVEL_TRACKING, mu=2.0, beta=1.0, psi_ref=1.0)
    q, _, _ = fly_gamma(law, QUADRATIC, start, 40.0)
    assert QUADRATIC.value(q[None])[0] == pytest.approx(1.0, abs=1e-2)


def test_level_tracking_reaches_a_level_set_of_a_gaussian_field():
    law = MissionLaw(LEVEL_TRACKING, mu=20.0, beta=300.0, psi_ref=-9.0)
    q, _, _ = fly_gamma(law, GAUSSIAN, [60.0, 58.0], 400.0, dt=0.05, sign=-1.0)
    assert GAUSSIAN.value(q[None])[0] == pytest.approx(9.0, abs=0.05)


@pytest.mark.parametrize("start", [[0.5, 0.5], [3.5, 2.5]])
def test_level_monitoring_moves_along_the_level_set_at_the_required_speed(start):
    law = MissionLaw(LEVEL_MONITORING, mu=2.0, beta=3.0, psi_ref=1.0, speed=0.4)
    q, p, speeds = fly_gamma(law, QUADRATIC, start, 40.0)
    assert QUADRATIC.value(q[None])[0] == pytest.approx(1.0, abs=0.02)
    assert speeds[-500:].mean() == pytest.approx(0.4, abs=0.01)
    assert abs(np.dot(p, QUADRATIC.gradient(q[None])[0])) < 0.02  # tangent to the level curve


def test_level_monitoring_turns_counter_clockwise_around_a_minimum():
    law = MissionLaw(LEVEL_MONITORING, mu=2.0, beta=3.0, psi_ref=1.0, speed=0.4)
    q, p, _ = fly_gamma(law, QUADRATIC, [3.0, 1.5], 20.0)
    radial = q - np.array([2.0, 1.5])
    assert radial[0] * p[1] - radial[1] * p[0] > 0.0


def law_as_printed(law, psi, g, H, p):
    """u_r of one agent written out from (5.11), (5.16) and (5.21), for m = 2 or 3."""
    if law.kind == SOURCE_SEEKING:
        return -law.mu * g - law.beta * H @ p
    if law.kind == LEVEL_TRACKING:
        return -law.mu * (psi - law.psi_ref) * g - law.beta * H @ p
    R = np.zeros((g.size, g.size))
    R[0, 1], R[1, 0] = -1.0, 1.0
    n = g / np.linalg.norm(g)
    p_ref = law.speed * R @ n
    p_ref_rate = law.speed * R @ (np.eye(g.size) - np.outer(n, n)) @ H @ p / np.linalg.norm(g)
    return -law.mu * (psi - law.psi_ref) * g - law.beta * (p - p_ref) + p_ref_rate


@pytest.mark.parametrize("kind", [SOURCE_SEEKING, LEVEL_TRACKING, LEVEL_MONITORING])
@pytest.mark.parametrize("m", [2, 3])
def test_the_compiled_laws_are_the_printed_equations(kind, m):
    rng = np.random.default_rng(5)
    law = MissionLaw(kind, mu=1.3, beta=0.7, psi_ref=2.0, speed=0.4)
    psi = rng.normal(size=6)
    g = rng.normal(size=(6, m))
    H = rng.normal(size=(6, m, m))
    H = H + H.transpose(0, 2, 1)
    p = rng.normal(size=(6, m))
    expected = np.array([law_as_printed(law, psi[i], g[i], H[i], p[i]) for i in range(6)])
    np.testing.assert_allclose(law.acceleration(psi, g, H, p), expected, rtol=1e-12, atol=1e-12)


def test_level_monitoring_has_no_reference_velocity_where_the_gradient_vanishes():
    law = MissionLaw(LEVEL_MONITORING, mu=1.0, beta=2.0, psi_ref=0.0, speed=0.4)
    u = law.acceleration(np.array([1.0]), np.zeros((1, 2)), np.eye(2)[None], np.array([[0.3, -0.1]]))
    np.testing.assert_array_equal(u, [[-0.6, 0.2]])
