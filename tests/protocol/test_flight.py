"""Flying emulated drones through the real cflib: high-level commander, setpoints, watchdog, emergency stop, anchors."""

from __future__ import annotations

import struct
import threading
import time

import numpy as np
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.mem import MemoryElement

from cfswarm.cflib_backend.transport import CflibTransport
from cfswarm.swarm_state import References
from firmware_params import load_anchors, load_param_file

from cflib_harness import fly_for, linked, wait_flight, wait_until
from sim.crtp_services.crtp import PORT_SETPOINT_HL
from sim.loopback import served

LOCKED_BIT = 6
TAKEOFF_HEIGHT = 0.5


def telemetry_of(link):
    link.start_logging(20, 100)
    assert link.first_state.wait(5.0)
    return link.telemetry


def z_of(telemetry) -> float:
    return float(telemetry.snapshot()[0][0, 2])


def take_off(server, link, telemetry) -> None:
    """A 1 s takeoff, judged within 6 s of the drone's own time (a busy machine slows the emulator, not the flight)."""
    link.cf.high_level_commander.takeoff(TAKEOFF_HEIGHT, 1.0)
    assert wait_flight(server, lambda: abs(z_of(telemetry) - TAKEOFF_HEIGHT) < 0.05, 6.0), z_of(telemetry)


def test_high_level_takeoff_reaches_the_height_and_landing_stops_the_motors(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        telemetry = telemetry_of(link)
        take_off(one_drone, link, telemetry)
        assert telemetry.flying()[0]
        link.cf.high_level_commander.land(0.0, 1.0)
        assert wait_flight(one_drone, lambda: z_of(telemetry) < 0.05 and not telemetry.flying()[0], 8.0)


def test_position_setpoints_move_the_drone(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        telemetry = telemetry_of(link)
        take_off(one_drone, link, telemetry)
        start = telemetry.snapshot()[0][0].copy()
        target = start + np.array([0.4, -0.3, 0.2])

        def near_target() -> bool:
            link.cf.commander.send_position_setpoint(*target, 0.0)
            return bool(np.linalg.norm(telemetry.snapshot()[0][0] - target) < 0.05)

        assert wait_flight(one_drone, near_target, 8.0, poll_s=0.05)


def test_drone_stops_its_motors_when_setpoints_stop_for_two_seconds(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        telemetry = telemetry_of(link)
        take_off(one_drone, link, telemetry)
        hover = telemetry.snapshot()[0][0].copy()
        for _ in range(10):
            link.cf.commander.send_position_setpoint(*hover, 0.0)
            time.sleep(0.05)
        # The ground station goes silent: level-out after 0.5 s, then motors off and locked after 2 s.
        assert wait_flight(one_drone, lambda: (int(telemetry.supervisor_info[0]) >> LOCKED_BIT) & 1 == 1, 5.0)
        assert wait_flight(one_drone, lambda: z_of(telemetry) < 0.05, 5.0)


def test_emergency_stop_cuts_the_motors_and_latches(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        telemetry = telemetry_of(link)
        take_off(one_drone, link, telemetry)
        link.cf.supervisor.send_emergency_stop()
        assert wait_flight(one_drone, lambda: not telemetry.flying()[0] and z_of(telemetry) < 0.05, 5.0)
        handled = int(one_drone.firmware.router.handled[0, PORT_SETPOINT_HL])
        link.cf.high_level_commander.takeoff(TAKEOFF_HEIGHT, 1.0)
        assert wait_until(lambda: one_drone.firmware.router.handled[0, PORT_SETPOINT_HL] > handled, 5.0)
        fly_for(one_drone, 0.5)  # half of the takeoff's second, flown after it arrived
        assert (int(telemetry.supervisor_info[0]) >> LOCKED_BIT) & 1 == 1
        assert one_drone.swarm.truth_position[0, 2] < 0.05 and z_of(telemetry) < 0.05


def test_anchor_positions_sent_as_lpp_packets_are_read_back_through_loco_memory(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        moved = {3: (4.25, 0.5, 2.0), 6: (0.25, 2.75, 0.3)}
        for anchor_id, position in moved.items():
            link.cf.loc.send_short_lpp_packet(anchor_id, struct.pack("<Bfff", 0x01, *position))
        [memory] = link.cf.mem.get_mems(MemoryElement.TYPE_LOCO2)
        done = threading.Event()
        memory.update_id_list(lambda mem: mem.update_data(lambda _: done.set()))
        assert done.wait(5.0)
        for anchor_id, position in moved.items():
            anchor = memory.anchor_data[anchor_id]
            assert anchor.is_valid and np.allclose(anchor.position, position)


def test_three_drones_take_off_follow_full_state_setpoints_and_land_through_the_transport(cache_dir):
    with served(3) as server:
        transport = CflibTransport(server.uris, connect_timeout_s=20.0, cache_dir=cache_dir, rate_hz=20.0)
        try:
            transport.connect()
            transport.configure(load_param_file(), load_anchors())
            assert wait_flight(server, lambda: transport.estimator_converged().all(), 10.0)
            start = transport.states().positions.copy()
            transport.takeoff(TAKEOFF_HEIGHT, 1.5)
            heights = lambda: transport.states().positions[:, 2]  # noqa: E731
            up = wait_flight(server, lambda: np.all(np.abs(heights() - TAKEOFF_HEIGHT) < 0.05), 6.0)
            assert up, heights()
            target = start + np.array([0.3, 0.2, TAKEOFF_HEIGHT])
            references = References.hold(target)
            for _ in range(60):  # 3 s at 20 Hz
                transport.send(references)
                transport.advance(0.05)
            state = transport.states()
            assert state.valid.all() and np.all(np.linalg.norm(state.positions - target, axis=1) < 0.08)
            health = transport.health()
            assert health.link_ok.all() and np.all(health.packet_loss < 0.01) and np.all(health.battery_v > 3.5)
            transport.land(1.5)
            assert wait_flight(server, lambda: not transport.flying().any(), 8.0)
            with server.lock:
                assert np.all(server.swarm.truth_position[:, 2] == 0.0)  # down on the floor
            assert np.all(np.abs(transport.states().positions[:, 2]) < 0.15)  # the estimate within the LPS's error
        finally:
            transport.close()


def test_legacy_roll_pitch_yaw_thrust_setpoint_spins_the_motors_after_the_thrust_unlock(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        motors: list[int] = []
        config = LogConfig(name="motors", period_in_ms=20)
        config.add_variable("motor.m1")
        config.data_received_cb.add_callback(lambda ts, data, conf: motors.append(data["motor.m1"]))
        link.cf.log.add_config(config)
        config.start()

        def spinning() -> bool:
            link.cf.commander.send_setpoint(0.0, 0.0, 0.0, 20000)
            return bool(motors) and motors[-1] > 0

        link.cf.commander.send_setpoint(0.0, 0.0, 0.0, 0)  # the firmware's thrust lock opens on a zero-thrust packet
        assert wait_until(spinning, 3.0, poll_s=0.02)
        link.cf.commander.send_stop_setpoint()


def test_a_second_ground_station_session_on_the_same_drones_takes_off_again(cache_dir):
    """cflib's close sends a zero setpoint that holds the low-level priority; the next session's takeoff must still fly."""
    with served(2) as server:
        for session in range(2):
            transport = CflibTransport(server.uris, connect_timeout_s=20.0, cache_dir=cache_dir, rate_hz=20.0)
            try:
                transport.connect()
                transport.configure(load_param_file(), load_anchors())
                assert wait_flight(server, lambda: transport.estimator_converged().all(), 10.0)
                transport.takeoff(TAKEOFF_HEIGHT, 1.5)
                heights = lambda: transport.states().positions[:, 2]  # noqa: E731
                rose = wait_flight(server, lambda: np.all(heights() > TAKEOFF_HEIGHT - 0.1), 6.0)
                assert rose, f"session {session}: heights {transport.states().positions[:, 2]}"
                transport.land(1.5)
                assert wait_flight(server, lambda: not transport.flying().any(), 8.0)
            finally:
                transport.close()
