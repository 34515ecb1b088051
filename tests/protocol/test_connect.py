"""Connecting real cflib to emulated drones: the full connect sequence, the TOC cache, clear errors for dead drones."""

from __future__ import annotations

import socket
import threading

import pytest
from cflib.crazyflie.log import LogConfig

from cfswarm.cflib_backend.transport import CflibTransport
from cfswarm.transport import TransportError

from cflib_harness import linked, wait_until
from sim.loopback import LOOPBACK, free_base_port


def test_cflib_connects_and_reads_every_toc_entry_and_param_value(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir) as [link]:
        assert len(link.cf.log.toc.toc["stateEstimate"]) == 16
        assert link.cf.param.get_value("posCtlPid.thrustBase") == "36000"
        assert link.cf.platform.get_protocol_version() == 12


def test_reconnect_takes_both_tocs_from_the_cache(one_drone, cache_dir):
    with linked(one_drone.uris, cache_dir):
        pass
    served_once = one_drone.firmware.log.toc_items_served + one_drone.firmware.param.toc_items_served
    with linked(one_drone.uris, cache_dir) as [link]:
        assert link.cf.param.get_value("loco.mode") == "0"
    served_twice = one_drone.firmware.log.toc_items_served + one_drone.firmware.param.toc_items_served
    assert served_once > 0 and served_twice == served_once
    assert {f"log-{one_drone.firmware.log_toc.crc:08X}.json", f"param-{one_drone.firmware.param_toc.crc:08X}.json"} <= {
        p.name for p in cache_dir.iterdir()
    }


def connect_in_thread(transport: CflibTransport) -> tuple[threading.Thread, list[BaseException]]:
    errors: list[BaseException] = []

    def run() -> None:
        try:
            transport.connect()
        except BaseException as exc:  # handed to the test thread
            errors.append(exc)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread, errors


def test_drone_that_never_answers_is_a_connect_error_naming_it(cache_dir):
    silent = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    silent.bind((LOOPBACK, free_base_port(1)))  # receives everything, answers nothing
    uri = f"udp://{LOOPBACK}:{silent.getsockname()[1]}"
    transport = CflibTransport([uri], connect_timeout_s=1.0, cache_dir=cache_dir)
    try:
        thread, errors = connect_in_thread(transport)
        thread.join(10.0)
        assert not thread.is_alive(), "connect() did not return"
        assert isinstance(errors[0], TransportError) and uri in str(errors[0])
    finally:
        transport.close()
        silent.close()


def test_drone_with_nothing_listening_is_a_connect_error(cache_dir):
    uri = f"udp://{LOOPBACK}:{free_base_port(1)}"
    with pytest.raises(TransportError, match="could not connect to 1 of 1"):
        CflibTransport([uri], connect_timeout_s=5.0, cache_dir=cache_dir).connect()


def test_scan_probe_of_cflibs_udp_driver_gets_an_answer(one_drone):
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.settimeout(1.0)
    try:
        probe.connect((LOOPBACK, one_drone.base_port))
        probe.send(b"\xff")  # what UdpDriver.scan_interface sends to each port
        assert probe.recv(64)
    finally:
        probe.close()


def logged_heights(link) -> list[float]:
    """stateEstimate.z as the drone logs it every 20 ms, appended as it arrives (after the first sample)."""
    samples: list[float] = []
    config = LogConfig("heights", 20)
    config.add_variable("stateEstimate.z", "float")
    config.data_received_cb.add_callback(lambda _t, data, _c: samples.append(data["stateEstimate.z"]))
    link.cf.log.add_config(config)
    config.start()
    assert wait_until(lambda: samples, 5.0), "no log data"
    return samples


def test_a_quiet_client_keeps_its_log_stream_and_a_closed_one_loses_it(one_drone, cache_dir):
    """cflib's UDP driver sends nothing while idle (a Crazyradio would poll): silence is not a lost link."""
    with linked(one_drone.uris, cache_dir) as [link]:
        samples = logged_heights(link)
        quiet_from = float(one_drone.swarm.t)
        assert wait_until(lambda: float(one_drone.swarm.t) > quiet_from + 3.0, 20.0)
        received = len(samples)
        assert wait_until(lambda: len(samples) > received + 10, 5.0), "a client silent for 3 s lost its log stream"
    assert wait_until(lambda: one_drone.links_lost[0] == 1, 5.0), "the closed client's log blocks were kept"
    with one_drone.lock:
        assert (one_drone.firmware.log.block_ids[0] == -1).all()


def test_a_scan_probe_is_answered_without_taking_the_link_from_its_client(one_drone, cache_dir):
    """cfclient's scan probes every port; a drone in use answers it and keeps streaming to the client it has."""
    with linked(one_drone.uris, cache_dir) as [link]:
        samples = logged_heights(link)
        client = one_drone.clients[0]
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        probe.settimeout(5.0)
        try:
            probe.connect((LOOPBACK, one_drone.base_port))
            probe.send(b"\xff")
            assert probe.recv(64)
        finally:
            probe.close()
        received = len(samples)
        assert wait_until(lambda: len(samples) > received + 10, 5.0), "the scan took the log stream"
        assert one_drone.clients[0] == client and one_drone.links_lost[0] == 0
