"""CflibTransport when drones go away: land() and emergency_stop() return without raising, health says so."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from cflib_harness import wait_until
from sim.loopback import served
from cfswarm.cflib_backend.transport import CflibTransport
from cfswarm.transport import TransportError


def test_land_and_emergency_stop_return_when_every_link_is_gone(cache_dir):
    with served(2) as server:
        transport = CflibTransport(server.uris, connect_timeout_s=20.0, cache_dir=cache_dir, rate_hz=20.0)
        transport.connect()
    try:  # the emulator has stopped: every link is dead from here on
        assert wait_until(lambda: not transport.health().link_ok.any(), 5.0)
        finished = threading.Event()

        def shut_down() -> None:
            transport.land(1.0)
            transport.emergency_stop()
            finished.set()

        worker = threading.Thread(target=shut_down, daemon=True)
        worker.start()
        worker.join(10.0)
        assert finished.is_set(), "land()/emergency_stop() hung or raised on dead links"
        assert not transport.states().valid.any()
    finally:
        transport.close()


def test_health_reports_latency_and_no_loss_on_a_quiet_link(cache_dir):
    with served(2) as server:
        transport = CflibTransport(server.uris, connect_timeout_s=20.0, cache_dir=cache_dir, rate_hz=50.0)
        try:
            transport.connect()
            assert wait_until(lambda: np.all(transport.health().latency_p95_s > 0), 5.0)
            assert wait_until(lambda: np.all(transport.telemetry.state_packets >= 25), 5.0)  # 0.5 s of state
            health = transport.health()
            assert health.link_ok.all() and np.all(health.packet_loss == 0.0)
            assert np.all((health.latency_p95_s > 0) & (health.latency_p95_s < 1.0))
            assert np.all(health.battery_v > 3.5)
        finally:
            transport.close()


def test_configure_refuses_to_fly_when_a_param_reads_back_different(one_drone, cache_dir):
    transport = CflibTransport(one_drone.uris, connect_timeout_s=20.0, cache_dir=cache_dir)
    try:
        transport.connect()
        # An error-state UKF is not built into the firmware: the drone resolves 3 to the Kalman filter (2).
        with pytest.raises(TransportError, match="stabilizer.estimator = 2, not 3"):
            transport.configure({"stabilizer.estimator": 3}, None)
    finally:
        transport.close()


def test_configure_refuses_a_param_the_drone_does_not_have_before_writing_anything(one_drone, cache_dir):
    transport = CflibTransport(one_drone.uris, connect_timeout_s=20.0, cache_dir=cache_dir)
    try:
        transport.connect()
        with pytest.raises(TransportError, match="has no param posCtlPid.wKp"):
            transport.configure({"posCtlPid.xKp": 3.0, "posCtlPid.wKp": 1.0}, None)
        with one_drone.lock:
            assert one_drone.swarm.params.get(0, "posCtlPid.xKp") == 2.0
    finally:
        transport.close()
