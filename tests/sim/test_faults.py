"""Fault injection: lost drones, LPS outages and radio loss behave as the fault plan says."""

from __future__ import annotations

import numpy as np
import pytest

from cfswarm.sim_config import DroneLoss, FaultPlan
from sim.faults import DelayLine, FaultError, FaultInjector
from sim.swarm import CrazyflieSwarm

STARTS = np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0]])


def _flying_swarm(plan: FaultPlan) -> CrazyflieSwarm:
    swarm = CrazyflieSwarm(2, STARTS, np.random.default_rng(3), faults=plan, lps_noise=False, imu_noise=False)
    swarm.step(0.5)
    for i in range(2):
        swarm.hl_takeoff(i, 0.5, 0.0, True, 1.5)
    swarm.step(2.5)
    return swarm


def test_power_loss_stops_the_motors_and_the_drone_falls():
    swarm = _flying_swarm(FaultPlan(drone_lost=(DroneLoss(agent=1, t=3.5, kind="power"),)))
    swarm.step(1.5)
    assert np.all(swarm.motor_cmd[1] == 0) and swarm.truth_position[1, 2] == 0.0
    assert not swarm.link_up[1] and swarm.vbat[1] == 0.0
    assert abs(swarm.truth_position[0, 2] - 0.5) < 0.05


def test_lost_link_drops_streamed_setpoints_so_the_watchdog_brings_the_drone_down():
    swarm = _flying_swarm(FaultPlan(drone_lost=(DroneLoss(agent=0, t=3.5, kind="link"),)))
    hold = swarm.truth_position.copy()
    for _ in range(175):
        swarm.send_full_state_all(np.ones(2, dtype=bool), hold, np.zeros((2, 3)), np.zeros((2, 3)))
        swarm.step(0.02)
    assert swarm.hl_land(0, 0.0, 0.0, True, 2.0) is None
    assert swarm.truth_position[0, 2] == 0.0 and np.all(swarm.motor_cmd[0] == 0)
    assert abs(swarm.truth_position[1, 2] - 0.5) < 0.05


def test_lost_link_leaves_a_high_level_flight_hovering_on_board():
    swarm = _flying_swarm(FaultPlan(drone_lost=(DroneLoss(agent=0, t=3.2, kind="link"),)))
    swarm.step(3.0)
    assert not swarm.link_up[0] and abs(swarm.truth_position[0, 2] - 0.5) < 0.05


def test_lps_outage_lets_the_kalman_variance_grow():
    swarm = _flying_swarm(FaultPlan(lps_outages=((3.0, 5.0),)))
    before = np.array(swarm.kalman_variance)
    swarm.step(1.5)
    assert np.all(swarm.kalman_variance > 10 * before)


def test_fault_plan_naming_a_missing_agent_is_refused():
    with pytest.raises(FaultError, match="agent 5"):
        FaultInjector(FaultPlan(drone_lost=(DroneLoss(agent=5, t=1.0),)), 3, np.random.default_rng(0))


def test_delay_line_releases_items_after_the_latency_in_order():
    line = DelayLine(0.05)
    line.put(1.0, "a")
    line.put(1.01, "b")
    assert line.pop_due(1.04) == []
    assert line.pop_due(1.06) == ["a", "b"]


def test_radio_counts_as_connected_only_while_packets_arrive():
    swarm = CrazyflieSwarm(1, STARTS[:1], np.random.default_rng(3), lps_noise=False, imu_noise=False)
    assert not swarm.radio_connected[0]
    swarm.emergency_stop_keepalive(0)
    swarm.step(0.5)
    assert swarm.radio_connected[0]
    swarm.step(0.6)
    assert not swarm.radio_connected[0]
