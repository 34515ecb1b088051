"""The fault matrix over the real cflib stack: emulated drones on UDP, the ground station in its own process.

The drones are served in this process (so their true state can be watched); `cfswarm fly --uris`
runs as a child process that is killed, interrupted, or loses a drone mid-flight.
"""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cfswarm.mission import load_mission
from cfswarm.record import read
from sim.faults import FaultInjector
from sim.loopback import served

MISSIONS = Path(__file__).resolve().parent.parent / "data" / "missions"
MIN_TRUE_SEPARATION_M = 0.15
GROUND_Z_M = 0.05
FLIGHT_TIMEOUT_S = 120.0
LOSS_INTO_FLOCK_S = 3.0  # where the mission's t = 10 s falls in an in-process flight's 10 s flock
WATCHDOG_FALL_S = 5.0  # the supervisor's 2 s without setpoints, then a fall from flight height, with margin
FLIGHT_WALL_CAP_S = 60.0  # wall seconds beyond a flight-time wait after which the emulator counts as stopped


class TruthWatch:
    """Samples the served drones' true positions at 50 Hz in a thread, to check the invariants afterwards."""

    def __init__(self, server):
        self.server = server
        self.samples: list[np.ndarray] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=5)

    def _run(self):
        while not self._stop.wait(0.02):
            self.samples.append(np.array(self.server.swarm.truth_position))

    def assert_safe(self, mission):
        truth = np.array(self.samples)
        assert truth.shape[0] > 100
        airborne = truth[:, :, 2] > GROUND_Z_M
        for k in np.flatnonzero(airborne.sum(axis=1) >= 2):
            up = truth[k][airborne[k]]
            gaps = np.linalg.norm(up[:, None] - up[None], axis=-1) + np.eye(up.shape[0]) * 1e9
            assert gaps.min() >= MIN_TRUE_SEPARATION_M
        assert np.all(truth >= mission.arena_min - 1e-9) and np.all(truth <= mission.arena_max + 1e-9)


def default_signal_dispositions() -> None:
    """In the child before exec: SIGINT and SIGTERM as a terminal starts them, whatever this test run inherited."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextmanager
def start_flight(server, mission_file: Path, record: Path) -> Iterator[subprocess.Popen]:
    """`cfswarm fly --uris` against the served drones as a child process, killed on exit if still running."""
    command = [sys.executable, "-m", "cfswarm.cli", "fly", "--uris", ",".join(server.uris),
               "--mission", str(mission_file), "--record", str(record)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=default_signal_dispositions)
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()


def wait_for_line(process: subprocess.Popen, text: str, timeout_s: float) -> float:
    """Read the child's stderr until a line contains text; the wall time it arrived."""
    deadline = time.monotonic() + timeout_s
    seen = []
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        if not line and process.poll() is not None:
            break
        seen.append(line)
        if text in line:
            return time.monotonic()
    process.kill()
    out, err = process.communicate()
    raise AssertionError(f"the ground station never printed {text!r}; it said:\n{''.join(seen)}{err}{out}")


def wait_on_ground(server, flight_s: float = 6.0) -> np.ndarray:
    """The drones' true positions once all are on the ground or they have flown flight_s more seconds.

    Flight time, not wall time: a busy machine's emulator falls behind the wall clock, and a watchdog
    or a landing takes its time in the drone's clock.
    """
    start = float(server.swarm.t)
    deadline = time.monotonic() + flight_s + FLIGHT_WALL_CAP_S
    while float(server.swarm.t) - start < flight_s and time.monotonic() < deadline:
        if np.all(np.array(server.swarm.truth_position)[:, 2] < GROUND_Z_M):
            break
        time.sleep(0.1)
    return np.array(server.swarm.truth_position)


def fly_to_the_end(path: Path, record: Path, settle_s: float) -> tuple[subprocess.Popen, str, str, np.ndarray, TruthWatch]:
    """Serve the mission's drones, fly it through `cfswarm fly --uris` to its end; the child, its output,
    the drones' true positions once on the ground or settle_s of their flight later, and the watch over their
    whole flight.

    LPS outages are timed from the flock's start, as the drone-lost test times its loss: the emulator's clock
    starts when it is served, so on a busy machine an outage at the mission's t could fall in the takeoff.
    """
    mission = load_mission(path)
    windows = np.array(mission.sim.faults.lps_outages, dtype=float).reshape(-1, 2)
    armed_later = replace(mission.sim, faults=replace(mission.sim.faults,
                                                      lps_outages=tuple((math.inf, math.inf) for _ in windows)))
    with (served(mission.n_agents, mission.starts, armed_later, mission.anchors) as server, TruthWatch(server) as watch,
          start_flight(server, path, record) as flight):
        if windows.size:
            wait_for_line(flight, "phase flock", 60.0)
            with server.lock:  # the lockstep reads the injector's windows array in place
                server.swarm.faults.lps_outage_windows[:] = windows - windows[0, 0] + float(server.swarm.t) + LOSS_INTO_FLOCK_S
        out, err = flight.communicate(timeout=FLIGHT_TIMEOUT_S)
        final = wait_on_ground(server, settle_s)
    return flight, out, err, final, watch


@pytest.fixture
def short_mission():
    path = MISSIONS / "short-source-seeking.toml"
    return path, load_mission(path)


def test_killed_ground_station_leaves_drones_to_their_watchdog_and_a_readable_record(tmp_path, short_mission):
    path, mission = short_mission
    record = tmp_path / "killed.arrows"
    with (served(mission.n_agents, mission.starts, mission.sim, mission.anchors) as server, TruthWatch(server) as watch,
          start_flight(server, path, record) as flight):
        t0 = wait_for_line(flight, "phase configure", 60.0)
        wait_for_line(flight, "phase flock", 60.0)
        wait_for_line(flight, "] flock ", 60.0)  # the progress line 5 s into the flock: mid-flight on any machine
        killed_at = time.monotonic() - t0
        flight.send_signal(signal.SIGKILL)
        flight.wait(timeout=10)
        final = wait_on_ground(server)
        watch.samples.append(final)
    assert flight.returncode == -signal.SIGKILL
    assert np.all(final[:, 2] < GROUND_Z_M), "a drone stayed in the air after the ground station died"
    watch.assert_safe(mission)
    table = read(record)
    assert table.column("t").to_numpy()[-1] >= killed_at - 1.0 - 0.5  # flushed every second of flight


def test_ctrl_c_mid_flight_lands_every_drone(tmp_path, short_mission):
    path, mission = short_mission
    record = tmp_path / "interrupted.arrows"
    with (served(mission.n_agents, mission.starts, mission.sim, mission.anchors) as server, TruthWatch(server) as watch,
          start_flight(server, path, record) as flight):
        wait_for_line(flight, "phase flock", 60.0)
        wait_for_line(flight, "] flock ", 60.0)  # the progress line 5 s into the 10 s flock: mid-flight on any machine
        flight.send_signal(signal.SIGINT)
        out, _ = flight.communicate(timeout=FLIGHT_TIMEOUT_S)
        final = wait_on_ground(server, 2.0)
    assert flight.returncode == 130
    assert "Ctrl-C" in out and "landed: 3/3" in out
    assert np.all(final[:, 2] < GROUND_Z_M)
    watch.assert_safe(mission)
    phases = read(record).column("phase").to_pylist()
    assert phases[-1] == "done" and "land" in phases


def test_drone_lost_over_the_radio_falls_to_its_watchdog_while_the_flock_completes(tmp_path):
    path = MISSIONS / "short-source-seeking-drone-lost.toml"
    mission = load_mission(path)
    [loss] = mission.sim.faults.drone_lost
    # The emulator's clock starts when it is served, before the ground station has even started, so the mission's
    # loss time could fall in a slow machine's takeoff (the planner then hovers the drone, no watchdog); the loss is
    # scheduled instead LOSS_INTO_FLOCK_S of the drones' flight after the flock began.
    quiet = replace(mission.sim, faults=replace(mission.sim.faults, drone_lost=()))
    with (served(mission.n_agents, mission.starts, quiet, mission.anchors) as server, TruthWatch(server) as watch,
          start_flight(server, path, tmp_path / "lost.arrows") as flight):
        wait_for_line(flight, "phase flock", 60.0)
        with server.lock:
            lost = replace(loss, t=float(server.swarm.t) + LOSS_INTO_FLOCK_S)
            plan = replace(quiet.faults, drone_lost=(lost,))
            server.swarm.faults = FaultInjector(plan, mission.n_agents, server.swarm.faults.rng)
        out, err = flight.communicate(timeout=FLIGHT_TIMEOUT_S)
        final = wait_on_ground(server, WATCHDOG_FALL_S)
    # completed: 0 when the short flock of the three left also met its criteria, 3 when it did not (over real-time
    # UDP on a busy machine, luck of the timing); what this test proves is the lost drone's fall and the landing
    assert flight.returncode in (0, 3), err
    assert "completed" in out
    assert f"drone {loss.agent} lost" in err
    assert np.all(final[:, 2] < GROUND_Z_M), f"true heights {final[:, 2]}; the ground station said:\n{err}"
    watch.assert_safe(mission)


UDP_FAULTS = {
    "packet loss 10 %": ("setpoint_loss = 0.1\ntelemetry_loss = 0.1", True),
    "packet loss 30 %": ("setpoint_loss = 0.3\ntelemetry_loss = 0.3", True),
    "latency 50 ms": ("latency_s = 0.05", True),
    "2 s LPS outage": ("lps_outages = [[9.0, 11.0]]", True),
    "low battery": ("battery_start_v = 3.72", False),
}
LOW_BATTERY_LIMIT = "min_battery_v = 3.6"  # reached within the short flight from a 3.72 V start


@pytest.mark.parametrize("name", list(UDP_FAULTS))
def test_fault_over_the_radio_ends_with_every_drone_on_the_ground(tmp_path, name):
    faults, completes = UDP_FAULTS[name]
    path = tmp_path / "mission.toml"
    text = (MISSIONS / "short-source-seeking.toml").read_text().replace("min_battery_v = 3.3", LOW_BATTERY_LIMIT)
    path.write_text(text + f"\n[sim.faults]\n{faults}\n")
    record = tmp_path / "flight.arrows"
    flight, out, err, final, watch = fly_to_the_end(path, record, 3.0)
    # completed safely: 0 when the 10 s flock also met its criteria, 3 when it did not (under 30 % loss over real-time
    # UDP that is luck of the timing); aborted and landed: 1. What this test proves is the landing, below.
    assert flight.returncode in ((0, 3) if completes else (1,)), err
    assert ("completed" in out) == completes
    assert np.all(final[:, 2] < GROUND_Z_M)
    watch.assert_safe(load_mission(path))
    assert read(record).column("phase").to_pylist()[-1] == "done"
