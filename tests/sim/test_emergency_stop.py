"""Emergency stop and crash detection: motors stop at once, the drone falls to the floor and stays down."""

from __future__ import annotations

import numpy as np

from sim.control_stack.supervisor import BIT_CRASHED, BIT_LOCKED, CRASHED
from tests.sim.conftest import hovering_swarm


def test_emergency_stop_cuts_the_motors_at_once_and_latches():
    swarm = hovering_swarm(settle_s=1.0)
    swarm.emergency_stop(0)
    swarm.step(0.002)
    assert np.all(swarm.motor_cmd[0] == 0)
    swarm.step(1.5)
    assert swarm.truth_position[0, 2] == 0.0
    assert swarm.info(0) & BIT_LOCKED
    assert swarm.hl_takeoff(0, 0.5, 0.0, True, 2.0) == 16


def test_writing_stabilizer_stop_emergency_stops_the_drone():
    swarm = hovering_swarm(settle_s=1.0)
    swarm.params.set(0, "stabilizer.stop", 1)
    swarm.step(0.05)
    assert np.all(swarm.motor_cmd[0] == 0)


def test_emergency_stop_watchdog_stops_a_drone_whose_keepalives_cease():
    swarm = hovering_swarm(settle_s=1.0)
    swarm.emergency_stop_keepalive(0)
    swarm.step(0.9)
    assert np.any(swarm.motor_cmd[0] > 0)
    swarm.step(0.2)
    assert np.all(swarm.motor_cmd[0] == 0)


def _flip_and_drop(swarm) -> None:
    """Roll the drone over at 900 deg/s for 0.25 s, then hold that attitude at low thrust until it hits the floor."""
    swarm.send_manual(0, 900.0, 0.0, 0.0, 45.0, rate=True)
    swarm.step(0.25)
    swarm.send_manual(0, 0.0, 0.0, 0.0, 20.0, rate=True)
    swarm.step(0.5)


def test_drone_that_lands_on_its_back_is_detected_as_crashed_and_its_motors_stop():
    swarm = hovering_swarm(settle_s=1.0)
    _flip_and_drop(swarm)
    assert swarm.truth_position[0, 2] == 0.0
    assert swarm.acc_g[0, 2] < 0.0
    assert swarm.supervisor.state[0] == CRASHED and swarm.info(0) & BIT_CRASHED
    assert np.all(swarm.motor_cmd[0] == 0)


def test_crashed_drone_cannot_recover_while_it_lies_tumbled():
    swarm = hovering_swarm(settle_s=1.0)
    _flip_and_drop(swarm)
    assert swarm.recover(0) == (False, False)
