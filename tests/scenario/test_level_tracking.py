"""Level tracking and distribution (5.16) on simulated Crazyflies, in 2-D and 3-D: the built-in missions' outcomes."""

import copy

import numpy as np
import pytest
import tomllib

from cfswarm.mission import BUILTIN_DIR, MissionError, parse_mission
from cfswarm.record import read
from faults import assert_flight_was_safe, fly_in_process


def builtin(name):
    return tomllib.loads((BUILTIN_DIR / f"{name}.toml").read_text())


def flock_columns(path, n, names):
    """The flocking ticks' times (T,) and the named columns stacked (T, N, len(names))."""
    table = read(path)
    cols = {c: table.column(c).to_numpy(zero_copy_only=False).reshape(-1, n) for c in ("t", "phase", *names)}
    flocking = cols["phase"][:, 0] == "flock"
    return cols["t"][flocking, 0], np.stack([cols[c][flocking] for c in names], -1)


def fly(name, seed, tmp_path):
    raw = builtin(name)
    raw["sim"]["seed"] = seed
    flight = fly_in_process(raw, tmp_path / f"{name}.arrows")
    assert_flight_was_safe(flight)
    assert flight.result.completed and flight.result.landed.all()
    assert flight.mission.flocking.navigation == "per_agent" and flight.mission.flocking.hessian == "estimated"
    return flight


def resting(t, truth):
    """Each agent's mean speed (N,) over the last 30 s, as displacements over 2 s (100 ticks at 50 Hz)."""
    late = truth[t > t[-1] - 30.0]
    return np.linalg.norm(late[100:] - late[:-100], axis=-1).mean(axis=0) / 2.0


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_five_crazyflies_settle_spread_round_the_level_curve_and_rest(tmp_path, seed):
    """On the truth, measured here apart from the verdict: each drone's mean |Psi - 1| within 0.28 (10 cm where the
    ellipse is steepest), no gap along it wider than 1.5 times the even one (72 degrees of eccentric angle)."""
    flight = fly("level-tracking", seed, tmp_path)
    t, truth = flock_columns(flight.record, 5, ("true_x", "true_y"))
    late = truth[t > t[-1] - 30.0]
    level_error = np.abs((late - [2.0, 1.5]) ** 2 @ np.array([1.0, 2.0]) - 1.0).mean(axis=0)
    assert np.all(level_error < 0.28), level_error
    angles = np.sort(np.arctan2(np.sqrt(2.0) * (late.mean(0)[:, 1] - 1.5), late.mean(0)[:, 0] - 2.0))
    gaps = np.diff(np.append(angles, angles[0] + 2 * np.pi))
    assert gaps.max() < 1.5 * 2 * np.pi / 5, np.degrees(gaps)
    assert np.all(resting(t, truth) < 0.05)
    assert flight.result.verdict.met, flight.result.verdict.line()


def test_a_miss_on_the_level_is_the_lps_estimate_the_field_is_read_at(tmp_path):
    """Seed 3 misses level_error: the drone that rests 0.3 off the level in truth reads the field at its LPS
    estimate, 10 cm off, and there it is on the level."""
    flight = fly("level-tracking", 3, tmp_path)
    missed = {c.name for c in flight.result.verdict.criteria if not c.passed}
    assert missed == {"level_error"}
    t, both = flock_columns(flight.record, 5, ("true_x", "true_y", "x", "y", "psi"))
    late = both[t > t[-1] - 30.0]
    true_error = np.abs((late[..., :2] - [2.0, 1.5]) ** 2 @ np.array([1.0, 2.0]) - 1.0).mean(axis=0)
    worst = int(np.argmax(true_error))
    assert true_error[worst] > 0.28
    assert np.abs(late[:, worst, 4] - 1.0).mean() < 0.1  # its own reading
    assert np.linalg.norm(late[:, worst, 2:4] - late[:, worst, :2], axis=-1).mean() > 0.07


@pytest.mark.parametrize("seed", [2, 3, 5])
def test_six_crazyflies_settle_spread_over_the_level_sphere_and_rest(tmp_path, seed):
    """On the truth: each drone's mean distance from the sphere's centre within 10 cm of its 0.8 m radius, every
    direction from the centre within 85 degrees of a drone, so no hemisphere is left empty (an octahedron's drones
    leave at most 55 degrees), at rest."""
    flight = fly("level-tracking-3d", seed, tmp_path)
    assert flight.mission.dimension == 3
    t, truth = flock_columns(flight.record, 6, ("true_x", "true_y", "true_z"))
    late = truth[t > t[-1] - 30.0]
    offset = late - [2.0, 1.5, 1.25]
    radius = np.linalg.norm(offset, axis=-1).mean(axis=0)
    assert np.all(np.abs(radius - 0.8) < 0.1), radius
    directions = offset.mean(axis=0) / np.linalg.norm(offset.mean(axis=0), axis=-1, keepdims=True)  # (6, 3)
    probes = np.random.default_rng(0).normal(size=(2000, 3))
    probes /= np.linalg.norm(probes, axis=-1, keepdims=True)
    farthest = np.degrees(np.arccos(np.clip(probes @ directions.T, -1, 1)).min(axis=1).max())
    assert farthest < 85.0, farthest
    assert np.all(resting(t, truth) < 0.05)
    assert flight.result.verdict.met, flight.result.verdict.line()


def test_a_level_surface_wholly_above_the_takeoff_height_is_accepted_and_one_outside_the_arena_refused():
    raw = builtin("level-tracking-3d")
    raw["field"]["center"] = [2.0, 1.5, 1.7]  # a sphere from 1.2 m to 2.2 m, the drones taking off to 1.0 m
    raw["mission"]["psi_ref"] = 0.25
    assert parse_mission(copy.deepcopy(raw), "<test>", "test", None).psi_ref == 0.25
    raw["mission"]["psi_ref"] = 50.0
    with pytest.raises(MissionError, match="no level curve at 50.0 inside the arena") as refused:
        parse_mission(raw, "<test>", "test", None)
    assert refused.value.key == "mission.psi_ref"
