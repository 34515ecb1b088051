"""Localization services: anchor positions sent as LPP packets, what the tag knows, external positions."""

from __future__ import annotations

import numpy as np

from sim.swarm import CrazyflieSwarm

STARTS = np.array([[1.0, 1.0, 0.0]])


def _swarm() -> CrazyflieSwarm:
    return CrazyflieSwarm(1, STARTS, np.random.default_rng(4), lps_noise=False, imu_noise=False)


def test_tag_knows_every_anchor_once_it_has_heard_it():
    swarm = _swarm()
    assert not any(valid for _, valid in swarm.known_anchor_positions(0).values())
    swarm.step(0.5)
    known = swarm.known_anchor_positions(0)
    assert sorted(known) == list(range(8)) and all(valid for _, valid in known.values())
    assert known[4][0] == (4.0, 3.0, 0.15)


def test_anchor_position_sent_by_lpp_is_what_the_tags_then_use():
    swarm = _swarm()
    assert swarm.set_anchor_position(0, 4, 4.0, 3.0, 1.15) is True
    swarm.step(0.5)
    assert swarm.known_anchor_positions(0)[4][0] == (4.0, 3.0, 1.15)


def test_wrong_anchor_positions_bias_the_onboard_estimate():
    swarm = _swarm()
    for anchor_id in range(8):
        x, y, z = swarm.known_anchor_positions(0)[anchor_id][0]
        swarm.set_anchor_position(0, anchor_id, x + 0.5, y, z)
    swarm.params.set(0, "kalman.resetEstimation", 1)
    swarm.step(3.0)
    assert abs(swarm.est_position[0, 0] - (1.0 + 0.5)) < 0.1


def test_lpp_packet_for_an_anchor_the_installation_lacks_fails():
    assert _swarm().set_anchor_position(0, 42, 1.0, 1.0, 1.0) is False


def test_external_position_pulls_the_estimate():
    swarm = _swarm()
    for _ in range(20):
        swarm.external_position(0, 1.0, 1.0, 0.3)
    assert abs(swarm.est_position[0, 2] - 0.3) < 0.05
