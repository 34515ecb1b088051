"""Platform, supervisor, localization and param side effects as cflib sees them on an emulated drone."""

from __future__ import annotations

import threading

import numpy as np

from cflib_harness import linked, read_back, wait_flight, wait_until

PORT_PLATFORM, CHANNEL_VERSION = 13, 1


def test_platform_reports_firmware_version_and_device_type(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        answers: dict[int, bytes] = {}
        got_both = threading.Event()

        def on_platform(packet) -> None:
            data = bytes(packet.data)
            if packet.channel == CHANNEL_VERSION and data and data[0] in (1, 2):
                answers[data[0]] = data[1:]
                if len(answers) == 2:
                    got_both.set()

        link.cf.add_port_callback(PORT_PLATFORM, on_platform)
        link.send_payload(PORT_PLATFORM, CHANNEL_VERSION, b"\x01")
        link.send_payload(PORT_PLATFORM, CHANNEL_VERSION, b"\x02")
        assert got_both.wait(5.0)
        assert answers == {1: b"2026.08", 2: b"Crazyflie 2.1"}


def test_supervisor_bitfield_says_ready_to_fly_on_the_ground(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        supervisor = link.cf.supervisor
        assert wait_until(lambda: supervisor.can_fly, 5.0)
        assert supervisor.is_armed and not supervisor.is_flying and not supervisor.is_locked


def test_set_by_name_announces_the_new_value_to_cflib(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        link.cf.param.set_value_raw("posCtlPid.yKff", 0x06, 0.5)  # no reply is awaited; VALUE_UPDATED follows
        assert wait_until(lambda: link.cf.param.get_value("posCtlPid.yKff") == "0.5", 5.0)


def test_estimator_reset_request_is_consumed_by_the_drone(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        written = threading.Event()
        link.cf.param.add_update_callback(group="kalman", name="resetEstimation", cb=lambda *_: written.set())
        link.cf.param.set_value("kalman.resetEstimation", "1")
        assert written.wait(5.0), "the drone never acknowledged the write"
        assert wait_until(lambda: read_back(link, "kalman.resetEstimation") == "0", 5.0)


def test_external_position_pulls_the_onboard_estimate(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        link.start_logging(20, 100)
        assert link.first_state.wait(5.0)
        assert wait_until(lambda: np.isfinite(link.telemetry.snapshot()[0][0]).all(), 2.0)
        offset = link.telemetry.snapshot()[0][0] + np.array([0.5, 0.0, 0.0])

        def estimate_follows() -> bool:
            link.cf.extpos.send_extpos(*offset)
            return bool(abs(link.telemetry.snapshot()[0][0, 0] - offset[0]) < 0.1)

        assert wait_flight(one_drone, estimate_follows, 5.0)
