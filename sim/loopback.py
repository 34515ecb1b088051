"""Emulated drones on free loopback ports: for tests and benchmarks that must not collide with each other."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from cfswarm.sim_config import SimConfig
from firmware_params import AnchorLayout
from sim.serve import ServeError, Server, serve

LOOPBACK = "127.0.0.1"


def free_base_port(n: int) -> int:
    """A port p with UDP 127.0.0.1:p .. p+n-1 all free at this moment (the kernel picks p)."""
    for _ in range(100):
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        probe.bind((LOOPBACK, 0))
        base = probe.getsockname()[1]
        probe.close()
        if base + n > 65535:
            continue
        held = []
        try:
            for i in range(n):
                sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                held.append(sock)
                sock.bind((LOOPBACK, base + i))
            return base
        except OSError:
            continue
        finally:
            for sock in held:
                sock.close()
    raise ServeError(f"no {n} consecutive free UDP ports on {LOOPBACK}")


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
