"""Random and truncated datagrams never crash or stall an emulated drone: afterwards every drone still serves cflib."""

from __future__ import annotations

import socket
import struct

import numpy as np

from cflib_harness import linked, wait_until
from sim.loopback import LOOPBACK, served

DATAGRAMS = 100_000
BURST = 400
DRONES = 3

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


def test_every_drone_still_serves_cflib_after_100k_random_and_truncated_datagrams(cache_dir):
    rng = np.random.default_rng(20261213)
    datagrams = fuzz_datagrams(rng, DATAGRAMS)
    targets = rng.integers(0, DRONES, size=DATAGRAMS)
    with served(DRONES) as server:
        sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sender.setblocking(False)
        try:
            for start in range(0, DATAGRAMS, BURST):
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
                # Pace the bursts so the kernel's receive buffers never overflow: every datagram is processed.
                expected = before + sent
                assert wait_until(lambda target=expected: int(server.received.sum()) >= target, 10.0), "a drone stalled"
                while True:
                    try:
                        sender.recv(64)  # discard replies the fuzzed requests produced
                    except (BlockingIOError, ConnectionRefusedError):
                        break
        finally:
            sender.close()
        assert server.running
        assert int(server.received.sum()) >= DATAGRAMS * 0.99
        assert int(server.dropped.sum()) > DATAGRAMS // 10
        with linked(server.uris, cache_dir) as links:
            assert all(link.cf.param.get_value("deck.bcLoco") == "1" for link in links)
