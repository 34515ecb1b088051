"""The Mellinger controller, selected through stabilizer.controller = 2, flies the same drone."""

from __future__ import annotations

import numpy as np

from tests.sim.conftest import quiet_swarm


def test_mellinger_takes_off_and_hovers_at_the_commanded_height():
    swarm = quiet_swarm()
    swarm.params.set(0, "stabilizer.controller", 2)
    swarm.step(0.5)
    assert swarm.hl_takeoff(0, 0.5, 0.0, True, 2.0) == 0
    swarm.step(6.0)
    assert abs(swarm.truth_position[0, 2] - 0.5) < 0.05
    assert np.linalg.norm(swarm.truth_position[0, :2] - [1.0, 1.0]) < 0.05


def _sine_tracking_error(controller: int, feed_forward: bool) -> float:
    """Largest x error (m) tracking a 0.3 m, 0.25 Hz sine streamed as full-state setpoints (after 3 s of it)."""
    swarm = quiet_swarm()
    swarm.params.set(0, "stabilizer.controller", controller)
    swarm.step(0.5)
    swarm.hl_takeoff(0, 0.5, 0.0, True, 2.0)
    swarm.step(4.0)
    omega = 2 * np.pi * 0.25
    gain = 1.0 if feed_forward else 0.0
    errors = []
    for k in range(450):
        t = k * 0.01
        pos = [1.0 + 0.3 * np.sin(omega * t), 1.0, 0.5]
        vel = [gain * 0.3 * omega * np.cos(omega * t), 0.0, 0.0]
        acc = [-gain * 0.3 * omega**2 * np.sin(omega * t), 0.0, 0.0]
        swarm.send_full_state(0, pos, vel, acc, [0, 0, 0, 1], [0, 0, 0])
        swarm.step(0.01)
        errors.append(swarm.truth_position[0, 0] - pos[0])
    return float(np.max(np.abs(errors[300:])))


def test_mellinger_uses_the_full_state_velocity_and_acceleration_feed_forward():
    assert _sine_tracking_error(2, feed_forward=True) < 0.5 * _sine_tracking_error(2, feed_forward=False)


def test_pid_ignores_the_full_state_feed_forward_like_the_firmware():
    assert _sine_tracking_error(1, feed_forward=True) == _sine_tracking_error(1, feed_forward=False)
