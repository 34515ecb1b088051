"""Random and truncated datagrams never crash, stall or corrupt an emulated drone: cflib then connects, reads params, flies."""

from __future__ import annotations

import socket
import struct

import numpy as np

from cfswarm.cflib_backend.configure import verify_anchors, write_anchors
from firmware_params import load_anchors

from cflib_harness import linked, read_back, wait_flight, wait_until
from sim.loopback import LOOPBACK, served

DATAGRAMS = 50_000
BURST = 400
DRONES = 3
SEED = 20261213
TAKEOFF_HEIGHT_M = 0.5
ROSE_M = 0.3  # true height that says the takeoff worked: the LPS estimate alone is off by up to ~0.13 m on the floor
LANDED_M = 0.05
STATE_PERIOD_MS = 100
VARIANCE_PERIOD_MS = 100
HEADER_PORT_CHANNEL = 0xF3  # bits 2-3 of a CRTP header are the link's, ignored by the firmware
SUPERVISOR_COMMAND = 0x91  # port 9 channel 1: arm, recover, emergency stop, its watchdog
PLATFORM_COMMAND = 0xD0  # port 13 channel 0: the deprecated arm (1) and recover (2)
LOCALIZATION_GENERIC = 0x61  # port 6 channel 1: the deprecated emergency stop (3) and its watchdog (4)

# Well-formed requests of every service, the seeds that truncation and bit flips start from.
VALID_REQUESTS = [
    b"\xfd\x00", b"\xfc\x00" + struct.pack("<d", 1.0), b"\xdd\x00", b"\xdd\x01", b"\xdc\x01\x01", b"\xdc\x02",
    b"\x5d\x05", b"\x5c\x03", b"\x5c\x02\x05\x00", b"\x5d\x06\x01\x77\x00\x00", b"\x5d\x03\x01\x0a",
    b"\x5d\x04\x01", b"\x5d\x02\x01", b"\x5d\x07\x01\x22\x01\x00",
    b"\x4c\x01", b"\x4c\x02\x00", b"\x4d\x00" + struct.pack("<IB", 0x2000, 13), b"\x4e\x00" + struct.pack("<I", 0) + b"\x01",
    b"\x2c\x03", b"\x2c\x02\x03\x00", b"\x2d\x03\x00", b"\x2e\x10\x00" + struct.pack("<f", 2.0),
    b"\x2f\x07\x10\x00", b"\x2f\x04\x10\x00", b"\x2f\x08\x10\x00", b"\x2f\x00posCtlPid\x00xKp\x00\x06" + struct.pack("<f", 2.0),
    b"\x7c\x06" + bytes(28), b"\x7c\x07" + struct.pack("<ffff", 1.0, 1.0, 0.5, 0.0), b"\x7c\x00", b"\x7d\x00" + bytes(4),
    b"\x3c" + bytes(14), b"\x8c\x07\x00" + struct.pack("<ff?f", 0.5, 0.0, False, 1.0), b"\x8c\x03\x00",
    b"\x8c\x0c\x00\x00\x00" + struct.pack("<fffff", 1.0, 1.0, 0.5, 0.0, 1.0),
    b"\x6c" + struct.pack("<fff", 1.0, 1.0, 0.5), b"\x6d\x02\x01\x01" + struct.pack("<fff", 0.0, 0.0, 0.15),
    b"\x6d\x04", b"\x9c\x0c", b"\x9c\x05", b"\x9d\x01\x01", b"\x9d\x02", b"\x9d\x04",
]


def fuzz_datagrams(rng: np.random.Generator, count: int) -> list[bytes]:
    """count datagrams: a third random bytes, a third truncated valid requests, a third valid ones with bytes flipped."""
    out = []
    kinds = rng.integers(0, 3, size=count)
    for kind in kinds:
        if kind == 0:
            out.append(rng.integers(0, 256, size=int(rng.integers(0, 40)), dtype=np.uint8).tobytes())
            continue
        seed = VALID_REQUESTS[int(rng.integers(len(VALID_REQUESTS)))]
        if kind == 1:
            out.append(seed[: int(rng.integers(0, len(seed)))])
        else:
            data = bytearray(seed)
            position = int(rng.integers(1, len(data))) if len(data) > 1 else 0
            data[position] = int(rng.integers(0, 256))
            out.append(bytes(data))
    return out


def is_arm_or_stop_order(datagram: bytes) -> bool:
    """An order the drone must obey by arming, recovering or latching an emergency stop (tests/sim covers those).

    A latched stop, or a drone armed by the fuzz and then Locked when its fuzzed setpoints stop, can
    rightly never fly again; without these orders the fuzz runs on a disarmed drone, as on a bench.
    """
    if len(datagram) < 2:
        return False
    header, command = datagram[0] & HEADER_PORT_CHANNEL, datagram[1]
    return (header == SUPERVISOR_COMMAND or (header == PLATFORM_COMMAND and command in (1, 2))
            or (header == LOCALIZATION_GENERIC and command in (3, 4)))


def param_values(links) -> list[dict[str, str]]:
    """Every param value cflib read while connecting, per drone, by complete name."""
    return [{f"{group}.{name}": value for group, names in link.cf.param.values.items() for name, value in names.items()}
            for link in links]


def send_fuzz(server, datagrams: list[bytes], targets: np.ndarray) -> None:
    """Every datagram to its drone, in bursts the drones process in full before the next (no kernel buffer overflows)."""
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.setblocking(False)
    try:
        for start in range(0, len(datagrams), BURST):
            before = int(server.received.sum())
            sent = 0
            for datagram, drone in zip(datagrams[start:start + BURST], targets[start:start + BURST]):
                try:
                    sender.sendto(datagram, (LOOPBACK, server.base_port + int(drone)))
                    sent += 1
                except BlockingIOError:
                    continue
                except ConnectionRefusedError:  # ICMP left by a reply to this socket
                    continue
            expected = before + sent
            assert wait_until(lambda target=expected: int(server.received.sum()) >= target, 10.0), "a drone stalled"
            while True:
                try:
                    sender.recv(64)  # discard replies the fuzzed requests produced
                except (BlockingIOError, ConnectionRefusedError):
                    break
    finally:
        sender.close()


def truth_z(server) -> np.ndarray:
    with server.lock:
        return np.array(server.swarm.truth_position)[:, 2]


def test_every_drone_still_connects_reads_params_and_flies_with_cflib_after_random_and_truncated_datagrams(cache_dir):
    rng = np.random.default_rng(SEED)
    datagrams = [datagram for datagram in fuzz_datagrams(rng, DATAGRAMS) if not is_arm_or_stop_order(datagram)]
    targets = rng.integers(0, DRONES, size=len(datagrams))
    anchors = load_anchors()
    with served(DRONES, anchors=anchors) as server:
        with linked(server.uris, cache_dir) as links:
            before = param_values(links)
            for link in links:
                link.cf.supervisor.send_arming_request(False)
            assert wait_until(lambda: not any(link.cf.supervisor.is_armed for link in links), 5.0)

        send_fuzz(server, datagrams, targets)
        assert server.running
        assert int(server.received.sum()) >= len(datagrams) * 0.99
        assert int(server.dropped.sum()) > len(datagrams) // 10

        with linked(server.uris, cache_dir) as links:
            after = param_values(links)
            assert [set(values) for values in after] == [set(values) for values in before]
            rewritten = 0
            for link, old, new in zip(links, before, after):
                for name in sorted(n for n in old if new[n] != old[n]):  # what the fuzz's writes changed, set back
                    link.cf.param.set_value(name, old[name])
                    assert read_back(link, name) == old[name]
                    rewritten += 1
            assert rewritten > 0, "the fuzz wrote no param: its param writes never reached a drone"
            # Its LPP packets moved anchors and its external positions pulled the estimates: set both right, as cfswarm does.
            write_anchors(links, anchors)
            verify_anchors(links, anchors, 5.0)
            telemetry = links[0].telemetry  # linked() gives every link one Telemetry
            for link in links:
                link.start_logging(STATE_PERIOD_MS, VARIANCE_PERIOD_MS)
                link.cf.param.set_value("kalman.resetEstimation", "1")
            assert wait_until(lambda: all(read_back(link, "kalman.resetEstimation") == "0" for link in links), 5.0)
            telemetry.clear_variance()
            settled = wait_flight(server, lambda: bool(telemetry.converged().all()), 10.0)
            assert settled, "the estimators did not settle after the reset"
            for link in links:
                link.cf.supervisor.send_arming_request(True)
            assert wait_until(lambda: all(link.cf.supervisor.is_armed for link in links), 5.0)
            for link in links:
                # The fuzz's low-level setpoints disabled the planner: hand control back, then stop it to idle for a takeoff.
                link.cf.commander.send_notify_setpoint_stop()
                link.cf.high_level_commander.stop()
                link.cf.high_level_commander.takeoff(TAKEOFF_HEIGHT_M, 1.0)
            assert wait_flight(server, lambda: bool((truth_z(server) > ROSE_M).all()), 6.0), truth_z(server)
            for link in links:
                link.cf.high_level_commander.land(0.0, 1.0)
            assert wait_flight(server, lambda: bool((truth_z(server) < LANDED_M).all()), 6.0), truth_z(server)
