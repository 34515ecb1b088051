"""Emergency stop: motors stop at once, the drone falls to the floor and stays locked."""

from __future__ import annotations

import numpy as np

from sim.supervisor import BIT_LOCKED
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
