"""Emulated drones on free loopback ports: for tests and benchmarks that must not collide with each other."""

from __future__ import annotations

import os
import random
import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from cfswarm.sim_config import SimConfig
from firmware_params import AnchorLayout
from sim.serve import ServeError, Server, serve

LOOPBACK = "127.0.0.1"
FIRST_PORT = 20000  # above the registered services most machines run
PROBES = 200  # bases tried before giving up
EPHEMERAL_RANGE = Path("/proc/sys/net/ipv4/ip_local_port_range")

_cursor: int | None = None  # offset of the next base to try in this process's range
_cursor_lock = threading.Lock()


def free_base_port(n: int) -> int:
    """A port p with UDP 127.0.0.1:p .. p+n-1 all free at this moment, from this process's own range.

    Successive calls walk the range, so a port is not handed out again while a client of a test
    that just ended may still be sending to it.
    """
    global _cursor
    ports = _port_range()
    bases = len(ports) - n + 1
    if bases < 1:
        raise ServeError(f"no {n} consecutive UDP ports in {ports.start}..{ports.stop - 1}")
    for _ in range(min(bases, PROBES)):
        with _cursor_lock:
            offset = random.randrange(bases) if _cursor is None else _cursor % bases  # independent runs start apart
            _cursor = offset + n
        if _all_free(ports.start + offset, n):
            return ports.start + offset
    raise ServeError(f"no {n} consecutive free UDP ports on {LOOPBACK} in {ports.start}..{ports.stop - 1}")


def _port_range() -> range:
    """Ports below the kernel's ephemeral range, which no client socket is ever given, split evenly between the
    workers of a parallel pytest run (pytest-xdist's PYTEST_XDIST_WORKER gwK of PYTEST_XDIST_WORKER_COUNT) so
    two workers never probe the same port."""
    stop = _ephemeral_start()
    count = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw"))
    width = (stop - FIRST_PORT) // count
    start = FIRST_PORT + worker * width
    return range(start, start + width)


def _ephemeral_start() -> int:
    """The first port of the kernel's ephemeral range (Linux's default where it cannot be read)."""
    try:
        return int(EPHEMERAL_RANGE.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def _all_free(base: int, n: int) -> bool:
    """Whether UDP 127.0.0.1:base .. base+n-1 can all be bound now."""
    held = []
    try:
        for port in range(base, base + n):
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            held.append(sock)
            sock.bind((LOOPBACK, port))
        return True
    except OSError:
        return False
    finally:
        for sock in held:
            sock.close()


@contextmanager
def served(n: int, starts: np.ndarray | None = None, config: SimConfig | None = None,
           anchors: AnchorLayout | None = None) -> Iterator[Server]:
    """n emulated drones on free loopback ports, stopped on exit whatever happens."""
    for _ in range(5):
        server = serve(n, base_port=free_base_port(n), mission_starts=starts, config=config, anchors=anchors)
        try:
            server.start()
        except ServeError:  # another run took the ports between the probe and the bind
            continue
        try:
            yield server
        finally:
            server.stop()
        return
    raise ServeError("could not bind emulated drones on free ports")
