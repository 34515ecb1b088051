"""The high-level commander across cflib reconnects, as firmware 2026.08 behaves.

cflib's close_link sends a zero setpoint (port 3) before it closes. The firmware stops the
planner (IDLE) when it accepts a low-level setpoint, so a later takeoff is accepted; the zero
setpoint keeps its CRTP priority until a notify-setpoint-stop relaxes it (commander.c,
firmware PR 1298), which is the handover the firmware documents.
"""

from __future__ import annotations

import threading

import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

from cflib_harness import fly_for, wait_flight, wait_until
from sim.control_stack.commander import PRIORITY_CRTP
from sim.control_stack.high_level_commander import FLYING, IDLE
from sim.control_stack.supervisor import READY_TO_FLY

HEIGHT_M = 0.4
TOLERANCE_M = 0.05
CYCLES = 5


class HeightLog:
    """stateEstimate.z of one drone as cflib logs it every 20 ms."""

    def __init__(self, cf: Crazyflie):
        self.z = float("nan")
        self.arrived = threading.Event()
        self.config = LogConfig("hl_reconnect", 20)
        self.config.add_variable("stateEstimate.z", "float")
        self.config.data_received_cb.add_callback(self._on_data)
        cf.log.add_config(self.config)
        self.config.start()

    def _on_data(self, _timestamp: int, data: dict, _config: LogConfig) -> None:
        self.z = float(data["stateEstimate.z"])
        self.arrived.set()

    def near(self, height: float) -> bool:
        return abs(self.z - height) < TOLERANCE_M


def connect(uri: str, cache: str) -> SyncCrazyflie:
    cflib.crtp.init_drivers()
    return SyncCrazyflie(uri, cf=Crazyflie(rw_cache=cache))


def reset_estimator(cf: Crazyflie) -> None:
    """kalman.resetEstimation = 1, as cflib's swarm examples do before a flight; returns once the drone confirmed it."""
    confirmed = threading.Event()
    callback = lambda _name, _value: confirmed.set()  # noqa: E731
    cf.param.add_update_callback(group="kalman", name="resetEstimation", cb=callback)
    try:
        cf.param.set_value("kalman.resetEstimation", "1")
        assert confirmed.wait(5.0), "kalman.resetEstimation was not confirmed"
    finally:
        cf.param.remove_update_callback(group="kalman", name="resetEstimation", cb=callback)


def test_every_takeoff_after_a_reconnect_reaches_its_height(one_drone, cache_dir):
    uri = one_drone.uris[0]
    swarm = one_drone.swarm
    for cycle in range(CYCLES):
        with connect(uri, str(cache_dir)) as scf:
            reset_estimator(scf.cf)
            height = HeightLog(scf.cf)
            assert height.arrived.wait(5.0), f"cycle {cycle}: no log data"
            on_floor = wait_flight(one_drone, lambda: height.near(0.0), 5.0)  # in flight time: a busy machine lags
            assert on_floor, f"cycle {cycle}: estimate off the floor: {height.z}"
            # Landed drones re-arm 2 s + landedTimeout (3 s) after touchdown, and a takeoff in that cycle's three
            # supervisor ticks is refused as on a Crazyflie: a quick reconnect waits for the drone to be ready.
            assert wait_flight(one_drone, lambda: swarm.supervisor.state[0] == READY_TO_FLY, 10.0), f"cycle {cycle}"
            scf.cf.commander.send_notify_setpoint_stop()
            scf.cf.high_level_commander.takeoff(HEIGHT_M, 1.0)
            up = wait_flight(one_drone, lambda: height.near(HEIGHT_M), 6.0)
            assert up, f"cycle {cycle}: took off to {height.z} m"
            scf.cf.high_level_commander.land(0.0, 1.5)
            down = wait_flight(one_drone, lambda: swarm.truth_position[0, 2] == 0.0, 6.0)
            assert down, f"cycle {cycle}: never landed"
        with one_drone.lock:
            assert swarm.hl.state[0] == IDLE  # the closing zero setpoint stopped the planner


def test_a_takeoff_after_a_reconnect_waits_for_the_handover(one_drone, cache_dir):
    uri = one_drone.uris[0]
    with connect(uri, str(cache_dir)):
        pass
    swarm = one_drone.swarm
    with connect(uri, str(cache_dir)) as scf:
        scf.cf.high_level_commander.takeoff(HEIGHT_M, 1.0)
        assert wait_until(lambda: swarm.hl.state[0] == FLYING, 5.0), "the takeoff was refused"
        with one_drone.lock:
            assert swarm.commander.priority[0] == PRIORITY_CRTP
        fly_for(one_drone, 1.0)
        with one_drone.lock:
            assert swarm.truth_position[0, 2] == 0.0 and not swarm.motor_cmd[0].any()  # the zero setpoint still rules
        scf.cf.commander.send_notify_setpoint_stop()
        assert wait_flight(one_drone, lambda: abs(swarm.truth_position[0, 2] - HEIGHT_M) < 2 * TOLERANCE_M, 6.0)
        scf.cf.high_level_commander.land(0.0, 1.5)
        assert wait_flight(one_drone, lambda: swarm.truth_position[0, 2] == 0.0, 6.0)
