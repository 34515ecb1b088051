"""Generic and legacy setpoints as the firmware decodes them, and the commander's priorities."""

from __future__ import annotations

import numpy as np

from tests.sim.conftest import hovering_swarm, quiet_swarm


def test_legacy_thrust_stays_locked_until_a_zero_thrust_packet_arrives(swarm):
    swarm.send_legacy_rpyt(0, 0.0, 0.0, 0.0, 45000)
    swarm.step(0.05)
    assert np.all(swarm.motor_cmd[0] == 0)
    swarm.send_legacy_rpyt(0, 0.0, 0.0, 0.0, 0)
    swarm.send_legacy_rpyt(0, 0.0, 0.0, 0.0, 45000)
    swarm.step(0.05)
    assert np.all(swarm.motor_cmd[0] > 0)


def test_hover_setpoint_flies_body_frame_velocity_at_constant_height():
    swarm = hovering_swarm(settle_s=1.0)
    x0 = float(swarm.truth_position[0, 0])
    for _ in range(100):
        swarm.send_hover(0, 0.3, 0.0, 0.0, 0.6)
        swarm.step(0.02)
    assert 0.3 < swarm.truth_position[0, 0] - x0 < 0.7
    assert abs(swarm.truth_position[0, 2] - 0.6) < 0.05


def test_velocity_world_setpoint_with_yaw_rate_turns_the_drone_counter_clockwise():
    swarm = hovering_swarm(settle_s=1.0)
    for _ in range(50):
        swarm.send_velocity_world(0, 0.0, 0.0, 0.0, 45.0)
        swarm.step(0.02)
    assert 30.0 < swarm.est_rpy_deg[0, 2] < 60.0


def test_stop_setpoint_cuts_the_motors(swarm):
    swarm.step(0.2)
    swarm.hl_takeoff(0, 0.5, 0.0, True, 1.0)
    swarm.step(2.0)
    swarm.send_stop(0)
    swarm.step(0.01)
    assert np.all(swarm.motor_cmd[0] == 0)


def test_full_state_setpoints_to_all_drones_hold_each_where_asked():
    swarm = quiet_swarm(3)
    swarm.step(0.2)
    for i in range(3):
        swarm.hl_takeoff(i, 0.5, 0.0, True, 1.0)
    swarm.step(2.0)
    goal = np.array(swarm.truth_position) + [0.0, 0.4, 0.2]
    for _ in range(150):
        swarm.send_full_state_all(np.ones(3, dtype=bool), goal, np.zeros((3, 3)), np.zeros((3, 3)))
        swarm.step(0.02)
    assert np.allclose(swarm.truth_position, goal, atol=0.05)
