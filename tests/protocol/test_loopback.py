"""Free loopback ports for emulated drones: never in the kernel's ephemeral range, disjoint between the workers of a
parallel run, never the same block twice in a row, never a port that is taken."""

from __future__ import annotations

import socket

import pytest

from sim import loopback
from sim.loopback import LOOPBACK, free_base_port


def test_ports_lie_below_the_ephemeral_range_that_client_sockets_are_given():
    base = free_base_port(4)
    assert loopback.FIRST_PORT <= base and base + 4 <= loopback._ephemeral_start()


def test_successive_blocks_do_not_overlap():
    first, second = free_base_port(3), free_base_port(3)
    assert first + 3 <= second or second + 3 <= first


def test_the_workers_of_a_parallel_run_take_disjoint_ranges(monkeypatch):
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", "2")
    ranges = []
    for worker in ("gw0", "gw1"):
        monkeypatch.setenv("PYTEST_XDIST_WORKER", worker)
        ranges.append(loopback._port_range())
    assert ranges[0].stop <= ranges[1].start and len(ranges[0]) == len(ranges[1]) > 1000
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    assert free_base_port(2) in ranges[1]


def test_a_block_with_a_taken_port_is_skipped(monkeypatch):
    ports = loopback._port_range()
    taken = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        taken.bind((LOOPBACK, ports.start + 1))
        monkeypatch.setattr(loopback, "_cursor", 0)  # the next block tried would be start .. start + 2
        base = free_base_port(3)
    finally:
        taken.close()
    assert base == ports.start + 3


def test_no_range_fits_a_block_wider_than_it():
    with pytest.raises(loopback.ServeError, match="consecutive"):
        free_base_port(len(loopback._port_range()) + 1)
