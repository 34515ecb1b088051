"""Specification of the thesis's unicycle missions (IV and V) flown through the real runner on the LPV unicycle SIL."""

import numpy as np
import pytest

import sim
from cfswarm.mission import load_mission
from cfswarm.runner import MissionRunner

MISSIONS = "cfswarm/missions"


def fly(name: str, duration_s: float | None = None):
    mission = load_mission(f"{MISSIONS}/{name}.toml")
    if duration_s is not None:
        mission = mission.with_overrides(duration_s=duration_s)
    transport = sim.open_sim_transport(mission.sim, mission.starts, None, realtime=False)
    return MissionRunner(mission, transport, None, out=None).run()


def test_mission_iv_unicycles_gather_around_the_gaussian_source():
    result = fly("mission-iv-gaussian", duration_s=90.0)
    assert result.completed and result.landed.all()
    centroid = result.final_positions[:, :2].mean(axis=0)
    np.testing.assert_allclose(centroid, [50.0, 50.0], atol=2.5)
    assert result.final_psi.mean() > 9.8  # the peak is 10; a 6 m lattice of 10 around it reads about 9.9
    assert result.min_true_separation_m > 3.0


def test_mission_iv_two_groups_each_find_the_source_nearest_to_them():
    result = fly("mission-iv-two-sources", duration_s=25.0)
    assert result.completed
    group_a, group_b = result.final_positions[:5, :2], result.final_positions[5:, :2]
    np.testing.assert_allclose(group_a.mean(axis=0), [-3.0, 12.0], atol=0.5)
    np.testing.assert_allclose(group_b.mean(axis=0), [17.0, 5.0], atol=0.5)


def test_mission_v_unicycles_reach_the_level_curve_psi_9_and_circulate():
    result = fly("mission-v-level-monitoring", duration_s=45.0)
    assert result.completed
    assert result.final_psi.mean() == pytest.approx(9.0, abs=0.3)
    radius = np.linalg.norm(result.final_positions[:, :2].mean(axis=0) - [50.0, 50.0])
    assert radius == pytest.approx(20.5, abs=3.0)  # Psi = 9 is the circle of radius 20.5 m


def test_every_shipped_unicycle_mission_is_valid_and_uses_the_unicycle_model():
    for name in ("mission-iv-gaussian", "mission-iv-gaussian-20db", "mission-iv-two-sources",
                 "mission-iv-two-sources-5db", "mission-v-level-monitoring"):
        mission = load_mission(f"{MISSIONS}/{name}.toml")
        assert mission.sim.agent_model == "unicycle" and mission.n_agents == 10
        sources = mission.field.sources()[:, :2]
        assert np.all(sources >= mission.arena_min[:2]) and np.all(sources <= mission.arena_max[:2])
