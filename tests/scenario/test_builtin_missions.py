"""CI re-flies the built-in missions on simulated Crazyflies (full length) and checks they reach their goals."""

import numpy as np
import pytest
import tomllib

from cfswarm.mission import BUILTIN_DIR, load_mission
from cfswarm.record import read
from faults import assert_flight_was_safe, fly_in_process


def builtin(name):
    return tomllib.loads((BUILTIN_DIR / f"{name}.toml").read_text())


def flock_truth(path, n):
    table = read(path)
    cols = {c: table.column(c).to_numpy(zero_copy_only=False).reshape(-1, n) for c in ("t", "phase", "true_x", "true_y")}
    flocking = cols["phase"][:, 0] == "flock"
    return cols["t"][flocking, 0], np.stack([cols["true_x"][flocking], cols["true_y"][flocking]], -1)


SOURCE_SEEKING_TARGETS = {"distance_min_m": 0.25, "distance_max_m": 0.45, "centroid_m": 0.15, "speed_mps": 0.05}


def assert_settled_at_the_source(flight):
    """Issue 12's targets on the recorded truth, measured here independently of the verdict that also judges them."""
    assert_flight_was_safe(flight)
    assert flight.result.completed and flight.result.landed.all()
    t, truth = flock_truth(flight.record, 3)
    late = truth[t > t[-1] - 10.0]  # the last 10 s of flocking
    distance = np.linalg.norm(late - np.array([2.0, 1.5]), axis=-1).mean(axis=0)
    assert np.all((distance >= 0.25) & (distance <= 0.45)), distance
    assert np.linalg.norm(late.mean(axis=(0, 1)) - [2.0, 1.5]) < 0.15
    drift = np.linalg.norm(late[100:] - late[:-100], axis=-1).mean(axis=0) / 2.0  # 2 s displacements at 50 Hz
    assert np.all(drift < 0.05), drift
    assert flight.result.min_true_separation_m > 0.25


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_thesis_source_seeking_experiment_meets_its_targets_on_crazyflies_for_every_seed(tmp_path, seed):
    raw = builtin("source-seeking")
    raw["sim"]["seed"] = seed
    flight = fly_in_process(raw, tmp_path / "ss.arrows")
    assert_settled_at_the_source(flight)
    assert flight.result.verdict.met, flight.result.verdict.line()


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_the_experiment_with_only_d_given_flies_to_the_same_targets_on_derived_defaults(tmp_path, seed):
    raw = builtin("source-seeking")
    raw["flocking"] = {"d": raw["flocking"]["d"]}
    raw["mission"] = {"kind": "source_seeking", "success": SOURCE_SEEKING_TARGETS}
    raw["safety"] = {}
    raw["sim"] = {"seed": seed}
    flight = fly_in_process(raw, tmp_path / "defaults.arrows")
    assert flight.mission.flocking.navigation == "per_agent" and flight.mission.flocking.memory_s > 0
    assert_settled_at_the_source(flight)
    assert flight.result.verdict.met, flight.result.verdict.line()


def speed_along_the_ellipse(t, truth):
    """Each drone's mean speed along Psi = 1 (N,): its eccentric angle's advance times the ellipse's arc rate there."""
    theta = np.unwrap(np.arctan2(np.sqrt(2.0) * (truth[..., 1] - 1.5), truth[..., 0] - 2.0), axis=0)
    middle = 0.5 * (theta[1:] + theta[:-1])
    arc = np.sqrt(np.sin(middle) ** 2 + 0.5 * np.cos(middle) ** 2) * np.diff(theta, axis=0)  # |dP/dtheta| dtheta
    return arc.sum(axis=0) / (t[-1] - t[0])


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_level_monitoring_experiment_meets_its_targets_on_crazyflies_for_every_seed(tmp_path, seed):
    """Per-agent (5.21) on Algorithm 2, velocity matching relative to each drone's own p_ref: issue 12's targets
    on the recorded truth, measured here independently of the verdict that also judges them."""
    raw = builtin("level-monitoring")
    raw["sim"]["seed"] = seed
    flight = fly_in_process(raw, tmp_path / "lm.arrows")
    assert_flight_was_safe(flight, arena_tolerance_m=0.1)  # drone 1 starts 0.15 m from the wall
    assert flight.result.completed and flight.result.landed.all()
    assert flight.mission.flocking.navigation == "per_agent" and flight.mission.flocking.hessian == "estimated"
    t, truth = flock_truth(flight.record, 3)
    late = t > t[-1] - 30.0
    points = np.concatenate([truth, np.full(truth.shape[:2] + (1,), 0.5)], -1)
    level_error = np.abs(flight.mission.field.value(points)[late] - 1.0).mean(axis=0)
    assert np.all(level_error < 0.25), level_error
    speed = speed_along_the_ellipse(t[late], truth[late])
    assert np.all((speed >= 0.3) & (speed <= 0.5)), speed  # counter-clockwise at alpha = 0.4 +- 0.1
    table = read(flight.record)
    n = flight.mission.n_agents
    lambda2 = table.column("lambda2").to_numpy().reshape(-1, n)[:, 0]
    flocking = table.column("phase").to_numpy(zero_copy_only=False).reshape(-1, n)[:, 0] == "flock"
    assert np.mean(lambda2[flocking] > 1e-9) >= 0.95
    events = np.array(table.column("event").to_pylist(), dtype=object).reshape(-1, n)[flocking]
    assert not any("geofence" in (text or "") for text in events.ravel()), "the geofence held a drone while flocking"
    assert flight.result.verdict.met, flight.result.verdict.line()
