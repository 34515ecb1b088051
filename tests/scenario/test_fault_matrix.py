"""The fault matrix on simulated Crazyflies (in-process transport): every fault ends safely on the ground."""

import pytest

from cfswarm.record import read
from faults import FOUR_STARTS, assert_flight_was_safe, fly_in_process, short_mission

RADIO_FAULTS = {
    "packet loss 10 %": {"setpoint_loss": 0.1, "telemetry_loss": 0.1},
    "packet loss 30 %": {"setpoint_loss": 0.3, "telemetry_loss": 0.3},
    "latency 20 ms": {"latency_s": 0.02},
    "latency 50 ms": {"latency_s": 0.05},
    "LPS outliers": {"lps_outlier_rate": 0.05},
    "2 s LPS outage": {"lps_outages": [[8.0, 10.0]]},
}


@pytest.mark.parametrize("name", list(RADIO_FAULTS))
def test_mission_with_a_degraded_link_or_positioning_flies_and_lands_safely(tmp_path, name):
    flight = fly_in_process(short_mission(RADIO_FAULTS[name]), tmp_path / "f.arrows")
    assert_flight_was_safe(flight)
    assert flight.result.landed.all()


def test_drone_lost_mid_flight_is_left_to_its_watchdog_and_the_flock_goes_on(tmp_path):
    faults = {"drone_lost": [{"agent": 3, "t": 9.0, "kind": "link"}]}
    flight = fly_in_process(short_mission(faults, FOUR_STARTS), tmp_path / "f.arrows")
    assert_flight_was_safe(flight)
    assert flight.result.completed  # three drones are enough for the estimator in 2-D
    events = [e.text for e in flight.result.events]
    assert any("drone 3 lost" in text for text in events)


def test_losing_a_drone_below_the_estimators_minimum_lands_the_swarm(tmp_path):
    faults = {"drone_lost": [{"agent": 1, "t": 9.0, "kind": "power"}]}
    flight = fly_in_process(short_mission(faults), tmp_path / "f.arrows")
    assert_flight_was_safe(flight)
    assert not flight.result.completed
    assert "only 2 drones left" in flight.result.abort_reason


def test_low_battery_lands_the_swarm_and_says_why(tmp_path):
    flight = fly_in_process(short_mission({"battery_start_v": 3.75}, flock_s=200.0), tmp_path / "f.arrows")
    assert_flight_was_safe(flight)
    assert not flight.result.completed and "battery" in flight.result.abort_reason
    events = read(flight.record).column("event").to_pylist()
    assert any("battery" in text for text in events)
