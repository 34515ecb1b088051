"""Specification of the thesis's unicycle missions (IV and V) flown through the real runner on the LPV unicycle SIL."""

import numpy as np
import pytest

import sim
from cfswarm.mission import load_mission
from cfswarm.runner import MissionRunner

MISSIONS = "cfswarm/missions"


class FlockTrace:
    """Collects the measured states of the flock phase, tick by tick (a TickSink)."""

    def __init__(self):
        self.times, self.positions, self.velocities, self.psi = [], [], [], []

    def log_tick(self, tick) -> None:
        if tick.phase == "flock":
            self.times.append(tick.t)
            self.positions.append(tick.state.positions[:, :2].copy())
            self.velocities.append(tick.state.velocities[:, :2].copy())
            self.psi.append(tick.state.psi.copy())

    def log_event(self, event) -> None:
        pass

    def since(self, seconds: float):
        """(T,), (T, N, 2), (T, N, 2), (T, N) from `seconds` after the flock phase began."""
        times = np.array(self.times)
        keep = times >= times[0] + seconds
        return times[keep], np.array(self.positions)[keep], np.array(self.velocities)[keep], np.array(self.psi)[keep]


def fly(name: str, duration_s: float | None = None, trace: FlockTrace | None = None):
    mission = load_mission(f"{MISSIONS}/{name}.toml")
    if duration_s is not None:
        mission = mission.with_overrides(duration_s=duration_s)
    transport = sim.open_sim_transport(mission.sim, mission.starts, None, realtime=False)
    return MissionRunner(mission, transport, None, viz=trace, out=None).run()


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


def test_mission_v_unicycles_reach_the_level_curve_psi_9_and_circle_it_at_the_required_speed_without_oscillating():
    trace = FlockTrace()
    result = fly("mission-v-level-monitoring", duration_s=90.0, trace=trace)
    assert result.completed and result.landed.all()
    times, positions, velocities, psi = trace.since(30.0)  # on the curve by then
    centre = np.array([50.0, 50.0])
    # The flock goes round at the pace of alpha = 0.7 m/s on the curve (angular rate times 20.5 m);
    # its centroid, about 0.6 m inside the curve, is a little slower (0.685 m/s when written).
    offset = positions.mean(axis=1) - centre
    angular_rate = np.polyfit(times, np.unwrap(np.arctan2(offset[:, 1], offset[:, 0])), 1)[0]
    assert angular_rate * 20.5 == pytest.approx(0.7, rel=0.03)
    assert angular_rate * np.linalg.norm(offset, axis=1).mean() == pytest.approx(0.7, rel=0.05)
    # Every unicycle moves steadily at that speed: no oscillation of its own or through the filter.
    speed = np.linalg.norm(velocities, axis=2)  # (T, N)
    assert np.all(np.abs(speed.mean(axis=0) - 0.7) < 0.035)
    assert np.all(speed.std(axis=0) < 0.02)
    assert speed.max() < 0.75
    # On the curve: the flock of 10 at 4 m spacing straddles it, |grad Psi| is about 0.09 per metre.
    assert np.abs(psi - 9.0).mean() < 0.3
    radii = np.linalg.norm(positions - centre, axis=2)
    assert np.abs(radii.mean() - 20.5) < 1.5


def test_every_shipped_unicycle_mission_is_valid_and_uses_the_unicycle_model():
    for name in ("mission-iv-gaussian", "mission-iv-gaussian-20db", "mission-iv-two-sources",
                 "mission-iv-two-sources-5db", "mission-v-level-monitoring"):
        mission = load_mission(f"{MISSIONS}/{name}.toml")
        assert mission.sim.agent_model == "unicycle" and mission.n_agents == 10
        sources = mission.field.sources()[:, :2]
        assert np.all(sources >= mission.arena_min[:2]) and np.all(sources <= mission.arena_max[:2])
