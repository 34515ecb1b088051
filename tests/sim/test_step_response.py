"""A go_to step through the default PID cascade: rise time and overshoot of a Crazyflie on firmware defaults."""

from __future__ import annotations

import numpy as np

from tests.sim.conftest import hovering_swarm


def test_go_to_step_has_the_rise_time_and_overshoot_of_the_default_pid():
    swarm = hovering_swarm(settle_s=4.0)
    x0 = float(swarm.truth_position[0, 0])
    assert swarm.hl_go_to(0, x0 + 1.0, 1.0, 0.5, 0.0, 0.01) == 0
    xs = []
    for _ in range(400):
        swarm.step(0.01)
        xs.append(swarm.truth_position[0, 0] - x0)
    xs = np.array(xs)
    rise = (np.argmax(xs >= 0.9) - np.argmax(xs >= 0.1)) * 0.01
    overshoot = xs.max() - 1.0
    assert 0.5 <= rise <= 2.0
    assert 0.0 <= overshoot <= 0.2
    assert abs(xs[-1] - 1.0) < 0.1
