"""The supervisor's commander watchdog: level out after 500 ms without setpoints, motors off and locked after 2 s."""

from __future__ import annotations

import numpy as np
import pytest

from sim.control_stack.supervisor import BIT_LOCKED, LOCKED, WARNING_LEVEL_OUT
from tests.sim.conftest import hovering_swarm


@pytest.fixture(scope="module")
def abandoned():
    """A drone streaming position setpoints that then stop; its history sampled every 10 ms for 4 s."""
    swarm = hovering_swarm(settle_s=1.0)
    here = np.array(swarm.truth_position[0])
    for _ in range(50):
        swarm.send_position(0, here[0], here[1], 0.5, 0.0)
        swarm.step(0.02)
    last = swarm.t
    history = []
    for _ in range(400):
        swarm.step(0.01)
        history.append((swarm.t - last, int(swarm.supervisor.state[0]), float(swarm.motor_cmd[0].max()),
                        float(swarm.truth_position[0, 2]), np.array(swarm.truth_velocity[0])))
    return swarm, history


def test_drone_levels_out_half_a_second_after_setpoints_stop(abandoned):
    _, history = abandoned
    first = next(age for age, state, *_ in history if state == WARNING_LEVEL_OUT)
    assert 0.5 <= first <= 0.55


def test_motors_stop_two_seconds_after_setpoints_stop(abandoned):
    _, history = abandoned
    running = [age for age, _, motor, *_ in history if motor > 0]
    assert 1.95 <= max(running) <= 2.1


def test_abandoned_drone_falls_and_rests_on_the_floor_locked(abandoned):
    swarm, history = abandoned
    age, state, motor, z, velocity = history[-1]
    assert state == LOCKED and motor == 0
    assert z == 0.0 and np.all(velocity == 0)
    assert swarm.info(0) & BIT_LOCKED
