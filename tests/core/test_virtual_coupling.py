"""flocking.coupling = "virtual": the virtual layer flocks on its own (q, p), so how far the agents lag their
references does not reach the flock; their readings and field estimates are carried from where they measured to q."""

import copy

import numpy as np
import pytest

from cfswarm.flocking_filter import FlockingFilter
from cfswarm.mission import MissionError, load_mission, parse_mission
from cfswarm.swarm_state import SwarmState

DT = 0.05  # Mission I's 20 Hz tick


def with_coupling(coupling: str, name: str = "mission-i-source-seeking"):
    raw = copy.deepcopy(load_mission(name).raw)
    raw["flocking"]["coupling"] = coupling
    return parse_mission(raw, "<test>", "test", None)


def fly_filter(mission, lag: np.ndarray, seed: int, ticks: int = 60) -> np.ndarray:
    """The agents start at rest at their starts, spread in height (a full-rank fit), where the virtual layer starts;
    then each tick they stand `lag` (N, 3) off their position references, with velocities made up from `seed`,
    and read the noise-free field there. Returns the position references (ticks, N, 3)."""
    n = mission.n_agents
    positions = np.column_stack([mission.starts[:, :2], np.random.default_rng(0).uniform(1.0, 4.0, n)])
    rng = np.random.default_rng(seed)
    flock = FlockingFilter(mission.flocking, mission.law, mission.field, mission.takeoff_height_m)
    valid = np.ones(n, dtype=bool)
    references = []
    for k in range(ticks):
        velocities = rng.normal(0.0, 0.3, (n, 3)) if k else np.zeros((n, 3))
        state = SwarmState(k * DT, positions, velocities, valid, mission.field.value(positions))
        out = flock.step(DT, state)
        references.append(out.references.position.copy())
        positions = out.references.position + lag
    return np.array(references)


@pytest.mark.parametrize("name", ["mission-i-source-seeking", "mission-ii-level-surface"])
def test_the_virtual_layer_flies_the_same_references_however_far_the_agents_lag_them(name):
    """A quadratic field is its own second-order Taylor model, so the readings and estimates carried to q are exact:
    agents 0.4 m off their references, moving anyhow, get the references of agents that track them perfectly, for
    the source-seeking law (5.11) on the gradient and the level law (5.16) on the reading too. With coupling
    "measured" the same lag moves the flock (the test can tell)."""
    n = load_mission(name).n_agents
    lag = np.random.default_rng(7).normal(size=(n, 3))
    lag *= 0.4 / np.linalg.norm(lag, axis=1, keepdims=True)
    virtual = with_coupling("virtual", name)
    tracked = fly_filter(virtual, np.zeros((n, 3)), seed=1)
    lagging = fly_filter(virtual, lag, seed=2)
    np.testing.assert_allclose(lagging, tracked, atol=1e-6)
    measured = with_coupling("measured", name)
    assert np.abs(fly_filter(measured, lag, seed=2) - fly_filter(measured, np.zeros((n, 3)), seed=1)).max() > 0.01


def test_virtual_coupling_is_recorded_in_force_and_measured_is_the_default():
    assert load_mission("source-seeking").in_force()["coupling"] == "measured"
    assert with_coupling("virtual").in_force()["coupling"] == "virtual"


@pytest.mark.parametrize("change, message", [
    ({"flocking": {"coupling": "loose"}}, "must be one of"),
    ({"flocking": {"coupling": "virtual"}, "mission": {"hessian": "identity"}}, "needs mission.gradient = mission.hes"),
    ({"flocking": {"coupling": "virtual"}, "mission": {"gradient": "true", "hessian": "true"}}, "got 'true' and 'true'"),
])
def test_a_bad_coupling_is_refused_naming_its_key(change, message):
    raw = copy.deepcopy(load_mission("mission-i-source-seeking").raw)
    for table, values in change.items():
        raw[table].update(values)
    with pytest.raises(MissionError, match=message) as refused:
        parse_mission(raw, "<test>", "test", None)
    assert refused.value.key == "flocking.coupling"


def test_certify_says_theorem_5_1_is_not_the_virtual_couplings_condition(capsys):
    from cfswarm.cli import main

    assert main(["certify", "--mission", "mission-i-source-seeking", "--gamma", "0.94"]) == 1  # as computed: not met
    out = capsys.readouterr().out
    assert "Theorem 5.1: c = 3.0000" in out and "flocking.coupling = 'virtual'" in out
    assert main(["certify", "--mission", "source-seeking", "--gamma", "0.94"]) == 1
    assert "coupling" not in capsys.readouterr().out
