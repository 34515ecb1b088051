"""Helpers of the protocol suite: bounded cflib connects and waits (free ports and served drones: sim.loopback)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from cfswarm.cflib_backend.link import DroneLink, close_all
from cfswarm.cflib_backend.telemetry import Telemetry
from cfswarm.cflib_backend.transport import init_cflib_drivers

CONNECT_WAIT_S = 20.0
FLIGHT_WALL_CAP_S = 60.0  # wall seconds beyond a flight-time wait after which the emulator counts as stopped


@contextmanager
def linked(uris: list[str], cache_dir) -> Iterator[list[DroneLink]]:
    """Real cflib Crazyflies connected to uris (bounded wait), closed on exit."""
    init_cflib_drivers()
    telemetry = Telemetry(len(uris), 10.0)
    links = [DroneLink(i, uri, cache_dir, telemetry) for i, uri in enumerate(uris)]
    try:
        for link in links:
            link.open()
        deadline = time.monotonic() + CONNECT_WAIT_S
        for link in links:
            assert link.finished.wait(max(0.0, deadline - time.monotonic())), f"{link.uri} never finished connecting"
            assert link.fully_connected.is_set(), link.failure
        yield links
    finally:
        close_all(links)


def wait_until(condition: Callable[[], bool], timeout_s: float, poll_s: float = 0.02) -> bool:
    """Poll condition until it holds or timeout_s passes; whether it held."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll_s)
    return condition()


def wait_flight(server, condition: Callable[[], bool], flight_s: float, poll_s: float = 0.02) -> bool:
    """Poll condition until it holds or the served drones have flown flight_s more seconds; whether it held.

    The emulator falls behind the wall clock when the machine is busy, so a bound on what a flight
    does is a bound in its own time; a stopped emulator still ends the wait after FLIGHT_WALL_CAP_S.
    """
    start = float(server.swarm.t)
    deadline = time.monotonic() + flight_s + FLIGHT_WALL_CAP_S
    while float(server.swarm.t) - start < flight_s and time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll_s)
    return condition()


def fly_for(server, flight_s: float) -> None:
    """Return once the served drones have flown flight_s more seconds of their own time."""
    start = float(server.swarm.t)
    flown = wait_until(lambda: float(server.swarm.t) - start >= flight_s, flight_s + FLIGHT_WALL_CAP_S)
    assert flown, "the emulator stopped"


def read_back(link, name: str, timeout_s: float = 5.0) -> str:
    """Ask the drone for one param and wait for its answer (cflib's cache is only what the drone said last)."""
    seen = threading.Event()
    group, short = name.split(".")

    def on_update(_name: str, _value: str) -> None:
        seen.set()

    link.cf.param.add_update_callback(group=group, name=short, cb=on_update)
    try:
        link.cf.param.request_param_update(name)
        assert seen.wait(timeout_s), f"no answer for {name}"
    finally:
        link.cf.param.remove_update_callback(group=group, name=short, cb=on_update)
    return link.cf.param.get_value(name)
