"""Specification of the Theorem 5.1 certificate: the constants, the verdict and where it flips, the identification."""

import numpy as np
import pytest

from cfswarm.flocking import PairPotential
from cfswarm.flocking_certificate import certify, field_lipschitz, identify_tracking_gain, potential_lipschitz
from cfswarm.lpv.certificate import FlockingCertificate, fit_arx, laplacian_norm_bound, smallest_damping, theorem_5_1_holds
from cfswarm.mission import load_mission


def test_condition_holds_just_above_the_smallest_damping_and_fails_just_below():
    gamma, c_v, c_psi, laplacian = 0.2, 3.0, 0.5, 12.0
    minimum = smallest_damping(gamma, c_v, c_psi, laplacian)
    assert theorem_5_1_holds(minimum * 1.001, gamma, c_v, c_psi, laplacian)
    assert not theorem_5_1_holds(minimum * 0.999, gamma, c_v, c_psi, laplacian)


def test_no_damping_satisfies_the_condition_when_gamma_is_one_or_more():
    assert smallest_damping(1.0, 1.0, 1.0, 1.0) is None
    assert not theorem_5_1_holds(1e9, 1.0, 1.0, 1.0, 1.0)


def test_mission_verdict_flips_at_the_smallest_damping():
    mission = load_mission("source-seeking")
    verdict = certify(mission, gamma=0.05)
    minimum = verdict.smallest_damping
    above = FlockingCertificate(0.05, minimum * 1.01, verdict.c_v, verdict.c_psi, verdict.laplacian_norm, "given")
    below = FlockingCertificate(0.05, minimum * 0.99, verdict.c_v, verdict.c_psi, verdict.laplacian_norm, "given")
    assert above.holds and not below.holds
    assert "HOLDS" in above.summary() and "does NOT hold" in below.summary()


def test_quadratic_field_lipschitz_constant_is_twice_its_largest_weight():
    mission = load_mission("source-seeking")  # Psi = (qx - 2)^2 + 2 (qy - 1.5)^2
    assert field_lipschitz(mission.field, mission.arena_min, mission.arena_max, 2, 0.5) == pytest.approx(4.0)


def test_gaussian_field_lipschitz_constant_is_its_curvature_at_the_peak():
    mission = load_mission("cfswarm/missions/mission-iv-gaussian.toml")  # 10 exp(-w |q - c|^2), w = 1/4000
    assert field_lipschitz(mission.field, mission.arena_min, mission.arena_max, 2, 0.5) == pytest.approx(2 * 10 / 4000, rel=1e-3)


def test_laplacian_bound_uses_the_lattice_degree_or_the_swarm_size():
    assert laplacian_norm_bound(3, 2) == 4.0
    assert laplacian_norm_bound(10, 2) == 12.0
    assert laplacian_norm_bound(30, 3) == 24.0


def test_potential_lipschitz_bounds_the_swarm_force_jacobian():
    potential = PairPotential(d=1.0, r=1.2, epsilon=0.1, h=0.2, a=5.0, b=5.0)
    rng = np.random.default_rng(4)
    n = 6
    bound = potential_lipschitz(potential, n, 2)

    def forces(flat):
        q = flat.reshape(n, 2)
        z = q[None, :, :] - q[:, None, :]  # z[i, j] = q_j - q_i
        pairs = potential.force(z.reshape(-1, 2)).reshape(n, n, 2)
        pairs[np.arange(n), np.arange(n)] = 0.0
        return pairs.sum(axis=1).ravel()

    for _ in range(5):
        q = rng.uniform(0.0, 2.0, size=2 * n)
        jacobian = np.column_stack([(forces(q + 1e-6 * e) - forces(q - 1e-6 * e)) / 2e-6 for e in np.eye(2 * n)])
        assert np.linalg.norm(jacobian, 2) <= bound


def test_arx_fit_recovers_a_known_discrete_lag():
    rng = np.random.default_rng(5)
    u = rng.normal(size=(2, 400))
    y = np.zeros_like(u)
    for k in range(1, u.shape[1]):
        y[:, k] = 0.8 * y[:, k - 1] + 0.5 * u[:, k - 1]
    model, residual = fit_arx(u, y, order=1, sample_time=0.1)
    assert model.A[0, 0] == pytest.approx(0.8) and model.B[0, 0] == pytest.approx(0.5)
    assert residual < 1e-12


def test_unicycle_tracking_gain_identified_from_the_sil_is_finite_and_below_one():
    mission = load_mission("cfswarm/missions/mission-iv-gaussian.toml")
    gamma, model = identify_tracking_gain(mission, excitation_s=30.0)
    assert model.is_stable()
    assert 0.0 < gamma < 1.0
