"""Whole missions on point-mass agents: the thesis experiments and the Gaussian / two-source fields."""

import numpy as np
import pytest

import sim
from cfswarm.mission import parse_mission
from flights import fly, point_mass

D = 0.6


@pytest.mark.parametrize("seed", [1, 2])
def test_flight_experiment_gathers_at_the_source_on_point_masses(source_seeking_raw, seed):
    raw = point_mass(source_seeking_raw)
    # 2 cm of position noise, as any positioning has: exact point masses arriving from two sides can
    # hold the symmetric chain drone-source-drone (its ends beyond r), which a Crazyflie's jitter breaks
    raw["sim"].update({"seed": seed, "position_noise_m": 0.02})
    result = fly(raw)
    assert result.completed and result.landed.all()
    distance = result.distance_to_source()
    assert np.all(distance < 0.6)  # in the triangle, or in the chain drone-source-drone
    centroid = result.final_positions[:, :2].mean(axis=0)
    np.testing.assert_allclose(centroid, [2.0, 1.5], atol=0.08)
    assert result.min_separation_m > 0.4
    assert result.final_lambda2 > 0.1


def test_level_monitoring_puts_every_point_mass_on_psi_1_each_on_its_own_estimate(level_monitoring_raw):
    result = fly(point_mass(level_monitoring_raw))
    assert result.completed
    judged = result.verdict.values()  # over the last 30 s, on the true positions
    assert judged["level_error"] < 0.15  # each agent on the curve, not the flock's mean
    assert 0.3 <= judged["curve_speed_mps"] <= 0.5  # alpha = 0.4: the alignment, relative to p_ref, does not brake
    assert judged["connected_fraction"] >= 0.95
    assert result.min_separation_m > 0.5 and result.final_lambda2 > 0.0


def gaussian_mission(starts, field, arena_max, d=6.0, **flocking):
    gains = {"d": d, "r": 1.2 * d, "a": 5.0, "b": 5.0, "c": 1.0, "mu": 200.0, "beta": 1.0, "c1": 0.05, "c2": 0.5}
    gains.update(flocking)
    return {
        "mission": {"kind": "source_seeking", "duration_s": 200.0, "rate_hz": 10.0, "takeoff_height_m": 0.5,
                    "takeoff_hold_s": 3.0, "dimension": 2, "gradient": "estimated", "hessian": "identity",
                    "navigation": "shared"},
        "field": field,
        "flocking": gains,
        "arena": {"min": [-60.0, -60.0, 0.0], "max": arena_max},
        "safety": {"min_separation_m": 0.5, "max_speed_mps": 2.0, "max_accel_mps2": 5.0, "geofence_margin_m": 0.5},
        "sim": {"agent_model": "point_mass", "seed": 3},
        "agents": [{"start": list(s)} for s in starts],
    }


def test_ten_agents_with_estimated_gradients_reach_the_gaussian_source():
    rng = np.random.default_rng(7)
    starts = np.array([20.0, 25.0]) + rng.uniform(0, 12, size=(10, 2))
    field = {"kind": "gaussian", "center": [50.0, 50.0], "weights": [0.1 / 400, 0.1 / 400], "amplitude": 10.0}
    raw = gaussian_mission(starts, field, [100.0, 100.0, 10.0])
    result = fly(raw)
    assert result.completed
    centroid = result.final_positions[:, :2].mean(axis=0)
    np.testing.assert_allclose(centroid, [50.0, 50.0], atol=2.0)
    assert result.distance_to_source().max() < 12.0


def test_two_groups_on_the_two_source_field_find_one_source_each():
    field = {"kind": "sum", "sense": "max", "terms": [
        {"kind": "gaussian", "center": [-3.0, 12.0], "weights": [0.01, 0.01], "amplitude": 9.0},
        {"kind": "gaussian", "center": [17.0, 5.0], "weights": [0.02, 0.02], "amplitude": 9.0}]}
    group_a = np.array([[-8.0, 16.0], [-7.0, 17.5], [-9.0, 18.0], [-7.5, 15.0], [-9.5, 16.5]])
    group_b = np.array([[21.0, 0.0], [22.5, 1.0], [21.5, -1.5], [23.0, -0.5], [20.0, 1.5]])
    results = []
    for group in (group_a, group_b):
        raw = gaussian_mission(group, field, [40.0, 40.0, 10.0], d=1.5, mu=20.0, c1=0.2)
        raw["arena"]["min"] = [-20.0, -10.0, 0.0]
        results.append(fly(raw))
    for result, source in zip(results, ([-3.0, 12.0], [17.0, 5.0])):
        assert result.completed
        np.testing.assert_allclose(result.final_positions[:, :2].mean(axis=0), source, atol=1.0)


def test_packet_loss_reaches_point_masses_as_stale_states_and_held_setpoints(source_seeking_raw):
    """sim.faults setpoint/telemetry loss acts on every agent model, so a campaign's loss axis means something here too."""
    raw = point_mass(source_seeking_raw)
    raw["mission"]["duration_s"] = 20.0
    clean = fly(raw)
    raw["sim"]["faults"] = {"setpoint_loss": 0.3, "telemetry_loss": 0.3}
    mission = parse_mission(raw, "<test>", "test", None)
    transport = sim.open_sim_transport(mission.sim, mission.starts, None, realtime=False)
    transport.connect()
    ages = []
    for _ in range(200):
        transport.advance(0.02)
        ages.append(transport.states().age)
    assert 0.2 < np.mean(np.array(ages) > 0) < 0.4  # about 30 % of the rounds report the last state heard
    lossy = fly(raw)
    assert clean.completed and lossy.completed
    assert not np.allclose(clean.final_positions, lossy.final_positions)
