"""Determinism: one seeded Generator per simulation; the same seed gives identical arrays bit for bit."""

from __future__ import annotations

import numpy as np

from sim.swarm import CrazyflieSwarm

STARTS = np.array([[1.0, 1.0, 0.0], [2.0, 1.5, 0.0]])


def _fly(seed: int) -> list[np.ndarray]:
    swarm = CrazyflieSwarm(2, STARTS, np.random.default_rng(seed))
    swarm.step(0.3)
    for i in range(2):
        swarm.hl_takeoff(i, 0.5, 0.0, True, 1.0)
    swarm.step(1.7)
    return [np.array(a) for a in (swarm.truth_position, swarm.est_position, swarm.motor_cmd, swarm.vbat, swarm.kalman_variance)]


def test_same_seed_gives_identical_arrays():
    for first, second in zip(_fly(5), _fly(5)):
        assert np.array_equal(first, second)


def test_different_seeds_give_different_estimates():
    assert not np.array_equal(_fly(5)[1], _fly(6)[1])


def _stepped(step_s: float) -> list[np.ndarray]:
    """A high-level takeoff (one period per lockstep call), then full-state setpoints (many periods per call),
    each flown for 1 s in steps of step_s."""
    swarm = CrazyflieSwarm(2, STARTS, np.random.default_rng(3))
    for i in range(2):
        swarm.hl_takeoff(i, 0.5, 0.0, True, 1.0)
    for _ in range(int(round(1.0 / step_s))):
        swarm.step(step_s)
    hold = STARTS + [0.0, 0.0, 0.5]
    swarm.send_full_state_all(np.ones(2, dtype=bool), hold, np.zeros((2, 3)), np.zeros((2, 3)))
    for _ in range(int(round(1.0 / step_s))):
        swarm.step(step_s)
    return [np.array(a) for a in (swarm.truth_position, swarm.est_position, swarm.kalman_variance, swarm.vbat)]


def test_the_result_does_not_depend_on_how_the_time_is_stepped():
    whole = _stepped(1.0)
    for step_s in (0.01, 0.004):
        for first, second in zip(whole, _stepped(step_s)):
            assert np.array_equal(first, second)
