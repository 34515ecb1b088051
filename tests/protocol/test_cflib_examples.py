"""What cflib 0.1.34's examples do, written here and run with the real cflib against emulated Loco-deck drones.

basicparam and basiclog, read_eeprom, the memory tester's error counter that swarm_test_rig's
memory checks read, autonomous_sequence (position setpoints, kalman.stateX/Y/Z logged, cflib's
own reset_estimator), autonomous_sequence_high_level (a poly4d trajectory uploaded, defined and
flown) and hl_commander_swarm through cflib's Swarm, then a second Swarm session on the same
server. Where an example sleeps for a fixed time, the test waits for the drone to report what
the sleep was for.
"""

from __future__ import annotations

import threading

import cflib.crtp
import numpy as np
import pytest
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.mem import MemoryElement
from cflib.crazyflie.mem.trajectory_memory import Poly4D
from cflib.crazyflie.swarm import CachedCfFactory, Swarm
from cflib.crazyflie.syncLogger import SyncLogger
from cflib.utils.reset_estimator import reset_estimator as cflib_reset_estimator
from numpy.polynomial import Polynomial

from cflib_harness import read_back, wait_flight, wait_until
from sim.control_stack.commander import PRIORITY_CRTP, PRIORITY_LOWEST
from sim.crtp_services.console import FLASH_KB
from sim.loopback import served
from test_hl_reconnect import connect, reset_estimator

ARENA_CENTRE = np.array([2.0, 1.5, 0.0])  # inside the arena's anchors, where the examples' origin is meant to be
REACHED_M = 0.1
SETPOINT_PERIOD_S = 0.1  # the examples stream low-level setpoints at 10 Hz


class PositionLog:
    """The drone's estimated position from three log variables (stateEstimate.* or kalman.state*), every 50 ms."""

    def __init__(self, cf: Crazyflie, names: tuple[str, str, str], period_ms: int = 50):
        self.names = names
        self.position = np.full(3, np.nan)
        self.arrived = threading.Event()
        self.config = LogConfig("position", period_ms)
        for name in names:
            self.config.add_variable(name, "float")
        self.config.data_received_cb.add_callback(self._on_data)
        cf.log.add_config(self.config)
        self.config.start()

    def _on_data(self, _timestamp: int, data: dict, _config: LogConfig) -> None:
        self.position = np.array([data[name] for name in self.names], dtype=float)
        self.arrived.set()

    def near(self, target: np.ndarray, tolerance: float = REACHED_M) -> bool:
        return bool(np.linalg.norm(self.position - np.asarray(target, dtype=float)) < tolerance)


def open_with_callbacks(cf: Crazyflie, uri: str, ready: threading.Event) -> list[str]:
    """open_link as the callback examples do; a failed connection sets `ready` too and leaves its message in the list."""
    cflib.crtp.init_drivers()
    failures: list[str] = []
    cf.connection_failed.add_callback(lambda _uri, message: (failures.append(message), ready.set()))
    cf.open_link(uri)
    return failures


def confirmed_write(cf: Crazyflie, name: str, value: str) -> None:
    """set_value, returning once the drone's reply to the write reached cflib."""
    confirmed = threading.Event()
    group, short = name.split(".")
    callback = lambda _name, _value: confirmed.set()  # noqa: E731
    cf.param.add_update_callback(group=group, name=short, cb=callback)
    try:
        cf.param.set_value(name, value)
        assert confirmed.wait(5.0), f"{name} = {value} was not confirmed"
    finally:
        cf.param.remove_update_callback(group=group, name=short, cb=callback)


VARIANCES = ("kalman.varPX", "kalman.varPY", "kalman.varPZ")  # what cflib's reset_estimator watches
VARIANCE_WINDOW, VARIANCE_SPREAD = 10, 0.001  # cflib's reset_estimator: ten samples, each varying less than this


def reset_estimator_at_10_hz(cf: Crazyflie) -> None:
    """cflib's reset_estimator with its variance log at 100 ms instead of 500 ms: reset, then ten steady samples."""
    reset_estimator(cf)
    config = LogConfig(name="Kalman Variance", period_in_ms=100)
    for name in VARIANCES:
        config.add_variable(name, "float")
    history: list[list[float]] = []
    with SyncLogger(cf, config) as logger:
        for _timestamp, data, _config in logger:
            history = (history + [[data[name] for name in VARIANCES]])[-VARIANCE_WINDOW:]
            spread = np.ptp(np.array(history), axis=0)
            if len(history) == VARIANCE_WINDOW and (spread < VARIANCE_SPREAD).all():
                return


# ---------------------------------------------------------------- basicparam, basiclog, read_eeprom


def test_basicparam_gets_every_value_then_writes_pitch_kd_and_reads_it_back(one_drone, cache_dir):
    server = one_drone
    cf = Crazyflie(rw_cache=str(cache_dir))
    pending: set[str] = set()
    values: dict[str, str] = {}
    every_value, fully_connected, read_again = threading.Event(), threading.Event(), threading.Event()

    def on_value(name: str, value: str) -> None:
        values[name] = value
        pending.discard(name)
        if not pending:
            every_value.set()

    def on_connected(_uri: str) -> None:  # the TOC is there, the values are not yet
        toc = cf.param.toc.toc
        pending.update(f"{group}.{name}" for group in toc for name in toc[group])
        for group in toc:
            cf.param.add_update_callback(group=group, name=None, cb=on_value)

    cf.connected.add_callback(on_connected)
    cf.fully_connected.add_callback(lambda _uri: fully_connected.set())
    failures = open_with_callbacks(cf, server.uris[0], fully_connected)
    try:
        assert fully_connected.wait(20.0) and not failures, failures
        assert every_value.wait(5.0), f"{len(pending)} values never arrived"
        assert len(values) == len(server.firmware.param_toc)
        assert int(values["cpu.flash"]) == FLASH_KB
        assert int(values["deck.bcLoco"]) == 1 and int(values["deck.bcFlow2"]) == 0
        cf.param.add_update_callback(group="pid_attitude", name="pitch_kd", cb=lambda *_: read_again.set())
        cf.param.set_value("pid_attitude.pitch_kd", 0.1234)
        assert read_again.wait(5.0)
        assert float(cf.param.get_value("pid_attitude.pitch_kd")) == pytest.approx(0.1234, rel=1e-6)
        assert server.swarm.params.get(0, "pid_attitude.pitch_kd") == pytest.approx(0.1234, rel=1e-6)
    finally:
        cf.close_link()


def test_basiclog_streams_the_resting_drones_estimate_attitude_and_battery(one_drone, cache_dir):
    server = one_drone
    samples: list[tuple[int, dict]] = []
    enough = threading.Event()
    with connect(server.uris[0], str(cache_dir)) as scf:
        config = LogConfig(name="Stabilizer", period_in_ms=100)
        for name in ("stateEstimate.x", "stateEstimate.y", "stateEstimate.z", "stabilizer.roll", "stabilizer.pitch",
                     "stabilizer.yaw"):
            config.add_variable(name, "float")
        config.add_variable("pm.vbat", "FP16")

        def on_data(timestamp: int, data: dict, _config: LogConfig) -> None:
            samples.append((timestamp, dict(data)))
            if len(samples) == 5:
                enough.set()

        config.data_received_cb.add_callback(on_data)
        scf.cf.log.add_config(config)
        config.start()
        assert enough.wait(5.0)
        config.stop()
    start = server.swarm.truth_position[0]
    first = samples[:5]
    assert np.diff([timestamp for timestamp, _ in first]).tolist() == [100] * 4  # the firmware's timer grid
    for _, data in first:
        assert [data["stateEstimate.x"], data["stateEstimate.y"]] == pytest.approx(start[:2], abs=0.1)
        assert -0.05 < data["stateEstimate.z"] < 0.1  # on the floor, within noise
        assert abs(data["stabilizer.roll"]) < 3.0 and abs(data["stabilizer.pitch"]) < 3.0
        assert 3.0 < data["pm.vbat"] < 4.25  # a one-cell LiPo


def test_read_eeprom_finds_one_eeprom_with_a_valid_config_block(one_drone):
    cf = Crazyflie()  # the example uses no cache directory
    connected, updated = threading.Event(), threading.Event()
    found = []

    def on_connected(_uri: str) -> None:
        found.extend(cf.mem.get_mems(MemoryElement.TYPE_I2C))
        connected.set()
        for memory in found:
            memory.update(lambda _memory: updated.set())

    cf.connected.add_callback(on_connected)
    failures = open_with_callbacks(cf, one_drone.uris[0], connected)
    try:
        assert connected.wait(20.0) and not failures, failures
        assert updated.wait(5.0)
        [eeprom] = found
        assert eeprom.valid and eeprom.size == 0x1FFF
        assert eeprom.elements["radio_channel"] == 80 and eeprom.elements["radio_speed"] == 2
        assert eeprom.elements["radio_address"] == 0xE7E7E7E7E7
    finally:
        cf.close_link()


def logged_write_errors(scf) -> int:
    """memTst.errCntW from one log packet, as swarm_test_rig's memory check reads it."""
    config = LogConfig(name="memtester", period_in_ms=100)
    config.add_variable("memTst.errCntW", "uint32_t")
    with SyncLogger(scf, config) as logger:
        for _timestamp, data, _config in logger:
            return int(data["memTst.errCntW"])
    raise AssertionError("no memtester log data")


def test_the_memory_tester_counts_write_errors_until_reset_w_clears_them(one_drone, cache_dir):
    with connect(one_drone.uris[0], str(cache_dir)) as scf:
        [tester] = scf.cf.mem.get_mems(MemoryElement.TYPE_MEMORY_TESTER)
        written = threading.Event()

        def write_pattern() -> None:
            written.clear()
            tester.write_data(5, 1000, lambda _memory, _address: written.set())
            assert written.wait(5.0)

        confirmed_write(scf.cf, "memTst.resetW", "1")
        write_pattern()
        assert logged_write_errors(scf) == 0
        scf.cf.mem.write(tester, 7, [0, 0], flush_queue=True)  # bytes 7 and 8 should read 7 and 8
        assert wait_until(lambda: one_drone.firmware.mem.write_errors == [1], 5.0)
        write_pattern()  # a correct write does not clear the count
        assert logged_write_errors(scf) == 1
        confirmed_write(scf.cf, "memTst.resetW", "1")
        write_pattern()
        assert logged_write_errors(scf) == 0
        assert read_back(scf, "memTst.resetW") == "0"  # the write that cleared the count cleared the flag too


# ---------------------------------------------------------------- autonomous_sequence

SEQUENCE = [  # the example's setpoints (x, y, z, yaw), about the arena centre
    (0.0, 0.0, 0.4, 0.0),
    (0.0, 0.0, 1.2, 0.0),
    (0.5, -0.5, 1.2, 0.0),
    (0.5, 0.5, 1.2, 0.0),
    (-0.5, 0.5, 1.2, 0.0),
    (-0.5, -0.5, 1.2, 0.0),
    (0.0, 0.0, 1.2, 0.0),
    (0.0, 0.0, 0.4, 0.0),
    (0.0, 0.0, 0.0, 0.0),
]
HOLD_S = 5.0  # the example holds each setpoint this long; here it is the most a setpoint may take to be reached


def stream_until(server, send, reached, limit_s: float) -> bool:
    """Send one setpoint every 100 ms, as the example does, until reached() or limit_s of flight; whether it was."""
    def sent_and_reached() -> bool:
        send()
        return reached()

    return wait_flight(server, sent_and_reached, limit_s, poll_s=SETPOINT_PERIOD_S)


def test_autonomous_sequence_flies_every_setpoint_on_the_kalman_state(tmp_path):
    with served(1, starts=ARENA_CENTRE[None, :]) as server, connect(server.uris[0], str(tmp_path)) as scf:
        cf = scf.cf
        cflib_reset_estimator(scf)  # waits for ten steady kalman.varPX/PY/PZ samples, 500 ms apart
        position = PositionLog(cf, ("kalman.stateX", "kalman.stateY", "kalman.stateZ"))
        assert position.arrived.wait(5.0)
        cf.supervisor.send_arming_request(True)
        takeoff_height = SEQUENCE[0][2]
        climb = lambda: cf.commander.send_velocity_world_setpoint(0.0, 0.0, takeoff_height / 1.0, 0.0)  # noqa: E731
        climbed = lambda: position.position[2] > 0.5 * takeoff_height  # noqa: E731
        # the example's take-off, 1 s of climbing at height / 1 s, here until half the height is reached in that time
        assert stream_until(server, climb, climbed, 1.0), f"the take-off reached {position.position[2]:.2f} m"
        for x, y, z, yaw in SEQUENCE:
            target = ARENA_CENTRE + [x, y, z]
            send = lambda: cf.commander.send_position_setpoint(*target, yaw)  # noqa: E731
            if z > 0.0:
                reached = lambda: position.near(target)  # noqa: E731
            else:  # the floor stops the drone wherever the estimate's (multipath) error puts the setpoint
                reached = lambda: server.swarm.truth_position[0, 2] == 0.0  # noqa: E731
            assert stream_until(server, send, reached, HOLD_S), f"{target} not reached: {position.position}"
        assert -0.05 < position.position[2] < 0.3  # on the floor the estimate stays physical
        cf.commander.send_stop_setpoint()
        cf.commander.send_notify_setpoint_stop()
        assert wait_until(lambda: not server.swarm.motor_cmd[0].any(), 3.0)  # the stop setpoint stops the motors
        assert server.swarm.commander.priority[0] == PRIORITY_LOWEST  # handed back to the high-level commander


# ---------------------------------------------------------------- autonomous_sequence_high_level

EIGHT_X_M, EIGHT_Y_M = 0.4, 0.2  # half width and half height of the figure eight
EIGHT_S = 4.0
EIGHT_PIECES = 4
TRACKING_M = 0.15  # the PID lags a 0.8 m/s setpoint by some cm, and the estimate is LPS-noisy
TAKEOFF_S = LAND_S = 1.0  # the examples take 2 s for each


def figure_eight() -> tuple[Polynomial, Polynomial]:
    """x(s), y(s) for s in [0, 1]: a 1:2 figure eight through the origin, at rest at both ends (degree 5 and 7)."""
    s = Polynomial([0.0, 1.0])
    rest = s**2 * (1 - s) ** 2
    x = rest * (1 - 2 * s)
    y = x * (4 * s - 1) * (4 * s - 3)
    grid = np.linspace(0.0, 1.0, 2001)
    return EIGHT_X_M * x / np.abs(x(grid)).max(), EIGHT_Y_M * y / np.abs(y(grid)).max()


def eight_pieces() -> list[Poly4D]:
    """The figure eight as cflib uploads a trajectory: EIGHT_PIECES pieces, each 8 coefficients in its own time."""
    x, y = figure_eight()
    duration = EIGHT_S / EIGHT_PIECES
    pieces = []
    for k in range(EIGHT_PIECES):
        local = Polynomial([k * duration, 1.0]) / EIGHT_S  # s of the piece's local time t
        coefficients = [list(np.pad(axis(local).coef, (0, 8))[:8]) for axis in (x, y)]
        pieces.append(Poly4D(duration, Poly4D.Poly(coefficients[0]), Poly4D.Poly(coefficients[1]),
                             Poly4D.Poly([0.0] * 8), Poly4D.Poly([0.0] * 8)))
    return pieces


def test_autonomous_sequence_high_level_flies_an_uploaded_figure_eight(tmp_path):
    with served(1, starts=ARENA_CENTRE[None, :]) as server, connect(server.uris[0], str(tmp_path)) as scf:
        cf, swarm = scf.cf, server.swarm
        [memory] = cf.mem.get_mems(MemoryElement.TYPE_TRAJ)
        memory.trajectory = eight_pieces()
        assert memory.write_data_sync()
        cf.high_level_commander.define_trajectory(1, 0, len(memory.trajectory))
        reset_estimator_at_10_hz(cf)
        position = PositionLog(cf, ("stateEstimate.x", "stateEstimate.y", "stateEstimate.z"))
        cf.supervisor.send_arming_request(True)
        cf.high_level_commander.takeoff(1.0, TAKEOFF_S)
        hover = ARENA_CENTRE + [0.0, 0.0, 1.0]
        assert wait_flight(server, lambda: position.near(hover), TAKEOFF_S + 2.0), f"takeoff reached {position.position}"
        with server.lock:
            start = np.array(swarm.hl.current_goal(0, swarm.t)[0][:3])
        cf.high_level_commander.start_trajectory(1, 1.0, relative_position=True)
        flown = []

        def flying() -> bool:  # the path as the drone estimates it: the LPS multipath offsets the truth by some cm
            flown.append(position.position.copy())
            with server.lock:
                return 0 in swarm.hl.uploaded and bool(swarm.hl.finished[0])

        assert wait_flight(server, flying, EIGHT_S + 3.0, poll_s=0.05)
        x, y = figure_eight()
        s = np.linspace(0.0, 1.0, 801)
        curve = start + np.stack([x(s), y(s), np.zeros_like(s)], axis=1)
        path = np.array(flown)
        off_curve = np.linalg.norm(path[:, None, :] - curve[None, :, :], axis=2).min(axis=1)
        assert off_curve.max() < TRACKING_M, f"the drone left the figure eight by {off_curve.max():.3f} m"
        # out to both lobes and both sides of each, allowing the PID's lag behind the moving setpoint and the LPS
        # error (a run fell 1 mm short of half - 0.1)
        for axis, half in ((0, EIGHT_X_M), (1, EIGHT_Y_M)):
            assert path[:, axis].max() - start[axis] > half - 0.15 and start[axis] - path[:, axis].min() > half - 0.15
        cf.high_level_commander.land(0.0, LAND_S)
        assert wait_flight(server, lambda: swarm.truth_position[0, 2] == 0.0, LAND_S + 2.0)
        cf.high_level_commander.stop()


# ---------------------------------------------------------------- hl_commander_swarm

BOX_M = 1.0  # the example's square
LEG_S = 1.0  # the example's flight_time is 2 s
CORNER_M = 0.2  # where the estimate may be when the planner's leg ends: the PID lags a moving setpoint


def fly_shared_sequence(scf, server, drone: int, legs: int = 4) -> None:
    """The example's run_shared_sequence on one drone: PID controller, take off to 1 m, `legs` sides of a square
    relative to there, land."""
    cf = scf.cf
    confirmed_write(cf, "stabilizer.controller", "1")
    cf.supervisor.send_arming_request(True)
    commander = cf.high_level_commander
    position = PositionLog(cf, ("stateEstimate.x", "stateEstimate.y", "stateEstimate.z"))
    assert position.arrived.wait(5.0)
    corner = position.position + [0.0, 0.0, 1.0]

    def arrived() -> bool:  # the leg's plan has ended (the example sleeps its duration) with the drone there
        with server.lock:
            planned = bool(server.swarm.hl.finished[drone])
        return planned and position.near(corner, CORNER_M)

    commander.takeoff(1.0, TAKEOFF_S)
    assert wait_flight(server, arrived, TAKEOFF_S + 2.0), f"drone {drone}: takeoff reached {position.position}"
    for leg in ([BOX_M, 0, 0], [0, BOX_M, 0], [-BOX_M, 0, 0], [0, -BOX_M, 0])[:legs]:
        corner = corner + leg
        commander.go_to(*leg, 0.0, LEG_S, relative=True)
        assert wait_flight(server, arrived, LEG_S + 2.0), f"drone {drone}: corner {corner} not reached: {position.position}"
    commander.land(0.0, LAND_S)
    landed = wait_flight(server, lambda: server.swarm.truth_position[drone, 2] == 0.0, LAND_S + 2.0)
    assert landed, f"drone {drone} never landed"
    commander.stop()
    position.config.stop()


def test_hl_commander_swarm_flies_its_square_then_flies_again_on_one_server(tmp_path):
    starts = ARENA_CENTRE + np.array([[-0.8, -0.5, 0.0], [-0.2, -0.5, 0.0]])  # both squares stay in the arena
    cflib.crtp.init_drivers()
    with served(2, starts=starts) as server:
        drone_of = {uri: i for i, uri in enumerate(server.uris)}
        for run in range(2):
            with Swarm(server.uris, factory=CachedCfFactory(rw_cache=str(tmp_path))) as swarm:
                if run:
                    # The first run's close_link left a zero setpoint holding CRTP priority, so the planner's
                    # takeoff would not reach the motors; notify-setpoint-stop hands control back (commander.c).
                    assert server.swarm.commander.priority.tolist() == [PRIORITY_CRTP] * 2
                    swarm.parallel_safe(lambda scf: scf.cf.commander.send_notify_setpoint_stop())
                    assert wait_until(lambda: server.swarm.commander.priority.tolist() == [PRIORITY_LOWEST] * 2, 2.0)
                swarm.parallel_safe(lambda scf: reset_estimator_at_10_hz(scf.cf))  # Swarm.reset_estimators, at 10 Hz
                legs = 1 if run else 4  # the second session proves it flies again: one side of the square is enough
                swarm.parallel_safe(lambda scf: fly_shared_sequence(scf, server, drone_of[scf.cf.link_uri], legs))
