"""CrazyflieTransport: the simulated swarm through cfswarm's Transport interface, as the runner uses it."""

from __future__ import annotations

import numpy as np
import pytest

from cfswarm.sim_config import FaultPlan, SimConfig
from cfswarm.swarm_state import References
from cfswarm.transport import TransportError
from firmware_params import load_anchors, load_param_file
from sim import open_sim_transport
from sim.crazyflie_transport import CrazyflieTransport

STARTS = np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [1.5, 2.0, 0.0]])


def _transport(**faults) -> CrazyflieTransport:
    config = SimConfig(seed=11, lps_noise=False, imu_noise=False, faults=FaultPlan(**faults))
    transport = open_sim_transport(config, STARTS, None, realtime=False)
    transport.connect()
    return transport


@pytest.fixture(scope="module")
def airborne():
    transport = _transport()
    transport.configure(load_param_file(), load_anchors())
    transport.takeoff(0.5, 2.0)
    for _ in range(150):
        transport.advance(0.02)
    return transport


def test_crazyflie_is_the_model_the_factory_opens():
    assert isinstance(_transport(), CrazyflieTransport)


def test_configure_writes_params_that_read_back():
    transport = _transport()
    transport.configure({"posCtlPid.zKp": 2.5, "loco.mode": 3}, None)
    assert transport.swarm.params.get(2, "posCtlPid.zKp") == 2.5
    assert transport.swarm.params.get(0, "loco.mode") == 3


def test_configure_refuses_an_unknown_param_naming_it():
    with pytest.raises(TransportError, match="posCtlPid.nope"):
        _transport().configure({"posCtlPid.nope": 1.0}, None)


def test_configure_refuses_a_read_only_param_naming_it():
    with pytest.raises(TransportError, match="deck.bcLoco"):
        _transport().configure({"deck.bcLoco": 0}, None)


def test_estimator_converges_after_configure():
    transport = _transport()
    transport.configure(load_param_file(), load_anchors())
    for _ in range(20):
        transport.advance(0.1)
    assert transport.estimator_converged().all()


def test_states_report_the_onboard_estimate_and_the_truth(airborne):
    state = airborne.states()
    assert state.valid.all()
    assert np.allclose(state.true_positions[:, 2], 0.5, atol=0.05)
    assert np.allclose(state.positions, state.true_positions, atol=0.05)
    assert not np.array_equal(state.positions, state.true_positions)


def test_streamed_references_move_the_drones(airborne):
    goal = STARTS + [0.3, 0.0, 0.6]
    for _ in range(150):
        airborne.send(References.hold(goal))
        airborne.advance(0.02)
    assert np.allclose(airborne.states().true_positions, goal, atol=0.06)
    assert airborne.flying().all()


def test_land_after_streaming_brings_every_drone_down_and_the_motors_stop():
    transport = _transport()
    transport.takeoff(0.5, 1.5)
    for _ in range(100):
        transport.advance(0.02)
    for _ in range(50):
        transport.send(References.hold(STARTS + [0.0, 0.0, 0.5]))
        transport.advance(0.02)
    transport.land(1.5)
    for _ in range(200):
        transport.advance(0.02)
    assert not transport.flying().any()
    assert np.allclose(transport.states().true_positions[:, 2], 0.0)


def test_emergency_stop_cuts_the_selected_drones_only():
    transport = _transport()
    transport.takeoff(0.5, 1.5)
    for _ in range(100):
        transport.advance(0.02)
    transport.emergency_stop(np.array([True, False, False]))
    transport.advance(0.01)
    assert np.all(transport.swarm.motor_cmd[0] == 0) and np.all(transport.swarm.motor_cmd[1:] > 0)


def test_setpoint_loss_shows_in_health():
    transport = _transport(setpoint_loss=0.3)
    for _ in range(200):
        transport.send(References.hold(STARTS))
        transport.advance(0.02)
    assert np.all(np.abs(transport.health().packet_loss - 0.3) < 0.1)


def test_telemetry_latency_delays_the_reported_state():
    transport = _transport(latency_s=0.1)
    transport.takeoff(0.5, 1.0)
    for _ in range(100):
        transport.advance(0.02)
    state = transport.states()
    assert np.all(state.age >= 0.1 - 1e-9) and state.valid.all()


def test_advance_returns_the_new_simulation_time():
    transport = _transport()
    assert transport.advance(0.25) == pytest.approx(0.25)
    assert transport.advance(0.013) == pytest.approx(0.263)
