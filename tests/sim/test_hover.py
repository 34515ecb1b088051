"""Hover: the default PID holds a noise-free drone in place at the motor command its mass needs."""

from __future__ import annotations

import numpy as np
import pytest

from firmware_params import load_crazyflie_constants
from tests.sim.conftest import hovering_swarm


@pytest.fixture(scope="module")
def hovering():
    return hovering_swarm(height=0.5, settle_s=8.0)


def test_hover_holds_within_a_few_centimetres_without_noise(hovering):
    start = np.array(hovering.truth_position[0])
    heights = []
    for _ in range(20):
        hovering.step(0.1)
        heights.append(hovering.truth_position[0, 2])
    assert np.all(np.abs(np.array(heights) - 0.5) < 0.03)
    assert np.linalg.norm(hovering.truth_position[0, :2] - start[:2]) < 0.01


def test_hover_motor_command_matches_the_configured_mass(hovering):
    constants = load_crazyflie_constants()
    command = float(hovering.motor_cmd[0].mean())
    assert 38000 <= command <= 43000
    assert command == pytest.approx(constants.hover_motor_command, rel=0.02)


def test_hovering_drone_is_level_and_still(hovering):
    assert np.all(np.abs(hovering.est_rpy_deg[0, :2]) < 1.0)
    assert np.linalg.norm(hovering.truth_velocity[0]) < 0.02
