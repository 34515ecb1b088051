"""A large swarm's lockstep in two threads, one per half of the drones, gives the one-thread numbers bit for bit."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from cfswarm.sim_config import FaultPlan
from firmware_params import load_crazyflie_constants
from firmware_params.param_file import CONTROLLER_MELLINGER
from sim.battery import Battery, battery_update
from sim.swarm import CrazyflieSwarm, _cores

N = 40
SIDE = 7


def _starts(n: int) -> np.ndarray:
    grid = np.stack(np.meshgrid(np.arange(SIDE), np.arange(SIDE)), -1).reshape(-1, 2)[:n] * 0.6 + 0.5
    return np.column_stack([grid, np.zeros(n)])


def _fly(split_min_drones: int, weak_drone: int | None = None) -> tuple[list[np.ndarray], CrazyflieSwarm]:
    """Take off with the high-level commander (one period per call), then fly full-state setpoints (many periods
    per call) with noise, packet loss, LPS outliers and an outage, some drones on Mellinger, one losing power;
    a weak drone's battery starts just above the charge the split needs, so the swarm stops splitting midway."""
    faults = FaultPlan(lps_outlier_rate=0.05, lps_outages=[(1.2, 1.4)])
    swarm = CrazyflieSwarm(N, _starts(N), np.random.default_rng(11), faults=faults, split_min_drones=split_min_drones)
    for i in range(0, N, 7):
        swarm.params.set(i, "stabilizer.controller", CONTROLLER_MELLINGER)
    if weak_drone is not None:
        swarm.battery.soc[weak_drone] = swarm.battery.safe_soc(0.0, swarm.constants.thrust_max_n) + 0.006
    for i in range(N):
        swarm.hl_takeoff(i, 0.6, 0.0, True, 1.0)
    swarm.step(1.5)
    hold = swarm.truth_position + [0.0, 0.0, 0.6]
    velocity = np.tile([0.2, -0.1, 0.0], (N, 1))
    for k in range(10):
        swarm.send_full_state_all(np.ones(N, dtype=bool), hold + velocity * 0.02 * k, velocity, np.zeros((N, 3)))
        swarm.step(0.02 if k % 2 else 0.13)
    swarm.battery.cut(np.arange(N) == 3)
    swarm.step(0.3)
    arrays = [np.array(a) for a in (
        swarm.truth_position, swarm.truth_velocity, swarm.truth_quaternion, swarm.est_position, swarm.est_velocity,
        swarm.estimator.covariance, swarm.motor_cmd, swarm.vbat, swarm.supervisor_info, swarm.gyro_deg, swarm.acc_g,
        swarm.lps.heard_latest, swarm.lps.heard_ever, swarm.lps.next_tx, swarm._pool.cursor,
    )]
    return arrays, swarm


@pytest.mark.skipif(_cores() < 2, reason="one core: the lockstep never splits")
@pytest.mark.parametrize("weak_drone", [None, 17])
def test_two_threads_give_the_one_thread_numbers(weak_drone):
    one, single = _fly(N + 1, weak_drone)
    two, split = _fly(2, weak_drone)
    assert single._second_half is None and split._second_half._cursor.any()
    for first, second in zip(one, two):
        assert np.array_equal(first, second, equal_nan=True)
    split.close()
    assert not [thread for thread in threading.enumerate() if thread.name.startswith("cfswarm-lockstep")]


def test_below_the_safe_charge_a_full_throttle_battery_may_die_above_it_not():
    constants = load_crazyflie_constants()
    battery = Battery(2, constants)
    duration = 0.14
    safe = battery.safe_soc(duration, constants.thrust_max_n)
    battery.soc[:] = [safe, safe - 0.05]
    full = np.full(2, 4.0 * constants.thrust_max_n)
    for _ in range(round(duration / 0.04)):
        battery_update(0.04, full, 1.0, battery.record, 0, 2)
    assert battery.powered.tolist() == [True, False]
