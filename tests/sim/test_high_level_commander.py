"""High-level commander: takeoff and land with the planner's smooth segments, and its return codes."""

from __future__ import annotations

import numpy as np

from sim.control_stack.high_level_commander import EBUSY, WRONG_STATE
from tests.sim.conftest import hovering_swarm, quiet_swarm


def test_takeoff_rises_to_the_commanded_height_in_the_commanded_time(swarm):
    swarm.step(0.5)
    assert swarm.hl_takeoff(0, 0.8, 0.0, True, 2.5) == 0
    swarm.step(1.25)
    assert 0.05 < swarm.truth_position[0, 2] < 0.7
    swarm.step(2.25)
    assert abs(swarm.truth_position[0, 2] - 0.8) < 0.08


def test_land_puts_the_drone_on_the_floor_and_stops_the_motors():
    swarm = hovering_swarm(settle_s=2.0)
    assert swarm.hl_land(0, 0.0, 0.0, True, 2.0) == 0
    swarm.step(3.0)
    assert swarm.truth_position[0, 2] == 0.0
    assert np.all(swarm.motor_cmd[0] == 0)
    assert np.all(swarm.truth_velocity[0] == 0)


def test_second_takeoff_while_flying_is_refused_as_wrong_state():
    swarm = hovering_swarm(settle_s=0.5)
    assert swarm.hl_takeoff(0, 1.0, 0.0, True, 2.0) == WRONG_STATE


def test_high_level_commands_return_ebusy_after_an_emergency_stop(swarm):
    swarm.emergency_stop(0)
    swarm.step(0.1)
    assert swarm.hl_takeoff(0, 0.5, 0.0, True, 2.0) == EBUSY


def test_low_level_setpoint_overrides_the_high_level_commander_until_notify_stop():
    swarm = hovering_swarm(settle_s=1.0)
    here = np.array(swarm.truth_position[0])
    swarm.send_position(0, here[0], here[1], 0.3, 0.0)
    assert swarm.hl_go_to(0, here[0], here[1], 1.0, 0.0, 1.0) == 0
    swarm.step(2.0)
    assert abs(swarm.truth_position[0, 2] - 0.3) < 0.05
    swarm.notify_setpoint_stop(0)
    assert swarm.hl_go_to(0, here[0], here[1], 1.0, 0.0, 1.0) == 0
    swarm.step(3.0)
    assert abs(swarm.truth_position[0, 2] - 1.0) < 0.08


def test_supervisor_info_on_the_ground_is_ready_to_fly():
    swarm = quiet_swarm()
    swarm.step(0.2)
    assert swarm.info(0) == 0x020E
