"""Emulated Crazyflies on UDP: one socket per simulated drone at 127.0.0.1:(base_port + i), the swarm in real time.

`serve()` builds the swarm and its firmware and returns a `Server` (start/stop, context
manager) whose one thread answers cflib's datagrams, steps the simulation to wall-clock time
and sends the log blocks that fall due. `main(argv)` is `cfswarm sim serve`.
"""

from __future__ import annotations

import argparse
import errno
import logging
import selectors
import socket
import sys
import threading
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from cfswarm.sim_config import SimConfig
from firmware_params import AnchorLayout, load_anchors
from sim.faults import DelayLine, present_release
from sim.radio_capacity import RadioCapacity

if TYPE_CHECKING:
    from sim.swarm import CrazyflieSwarm
from sim.crtp_services import EmulatedFirmware, crtp

logger = logging.getLogger(__name__)

DEFAULT_BASE_PORT = 19850
DEFAULT_HOST = "127.0.0.1"
STEP_S = 0.01  # the sim advances in 10 ms steps: the log period unit, and the firmware's position-loop rate
MAX_STEP_S = 0.05  # beyond this the sim has fallen behind wall time; it slips instead of bursting
DRAIN_LIMIT = 64  # datagrams read from one socket before the others get their turn
STOP_WAIT_S = 5.0
IP_RECVERR = 11  # linux/in.h; Python does not export it: ICMP errors of an unconnected socket, with their address
SCAN_PROBE = b"\xff"  # the null packet cflib's UdpDriver.scan_interface sends to every port
DEFAULT_SPACING_M = 0.5  # default start grid when no mission gives starts


class ServeError(RuntimeError):
    """The emulated drones could not be served (a port in use, a bad agent count)."""


def default_starts(n_agents: int) -> np.ndarray:
    """(N, 3) resting positions on the floor: a grid 0.5 m apart from (0.5, 0.5), rows of four."""
    index = np.arange(n_agents)
    return np.stack(
        [DEFAULT_SPACING_M * (1 + index % 4), DEFAULT_SPACING_M * (1 + index // 4), np.zeros(n_agents)], axis=1
    )


class Server:
    """N emulated Crazyflies behind UDP sockets, served by one thread that also runs the sim in real time."""

    def __init__(self, swarm: CrazyflieSwarm, n_agents: int, base_port: int = DEFAULT_BASE_PORT, host: str = DEFAULT_HOST,
                 radio: RadioCapacity | None = None):
        self.swarm = swarm
        self.n_agents = n_agents
        self.host = host
        self.base_port = base_port
        self.firmware = EmulatedFirmware(swarm, n_agents)
        present_release(self.firmware, swarm.faults.plan.firmware_version)
        self.clients: list[tuple[str, int] | None] = [None] * n_agents  # last address each drone heard from
        self.received = np.zeros(n_agents, dtype=np.int64)  # (N,) datagrams received
        self.sent = np.zeros(n_agents, dtype=np.int64)  # (N,) datagrams sent
        self.link_down_drops = np.zeros(n_agents, dtype=np.int64)  # (N,) datagrams lost to a simulated dead link
        self.send_errors = np.zeros(n_agents, dtype=np.int64)
        self.links_lost = np.zeros(n_agents, dtype=np.int64)  # (N,) times a client went away and took its log blocks
        self.slips = 0  # times the sim fell behind wall time and skipped ahead
        self.lock = threading.Lock()  # held while the serving thread touches the swarm
        self._sockets: list[socket.socket] = []
        self._selector: selectors.DefaultSelector | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._failure: BaseException | None = None
        plan = swarm.faults.plan
        self.radio_drops = np.zeros(n_agents, dtype=np.int64)  # (N,) setpoints and log packets lost to [sim.faults]
        self._telemetry_loss = plan.telemetry_loss
        self.radio = radio  # None: every datagram fits; else one Crazyradio's exchanges, shared
        self.radio_overflows = np.zeros(n_agents, dtype=np.int64)  # (N,) setpoints and log packets the radio had no room for
        self._uplink = DelayLine(plan.latency_s)
        self._downlink = DelayLine(plan.latency_s)

    @property
    def uris(self) -> list[str]:
        """cflib URIs of the drones, in agent order."""
        return [f"udp://{self.host}:{self.base_port + i}" for i in range(self.n_agents)]

    @property
    def dropped(self) -> np.ndarray:
        """(N,) datagrams each drone dropped as malformed or unexpected."""
        return self.firmware.dropped.copy()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> "Server":
        """Bind every drone's socket (all or none) and start serving; raises ServeError if a port is taken."""
        if self._thread is not None:
            return self
        selector = selectors.DefaultSelector()
        port = self.base_port
        try:
            for i in range(self.n_agents):
                port = self.base_port + i
                sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                self._sockets.append(sock)
                sock.bind((self.host, port))
                sock.setblocking(False)
                if sys.platform.startswith("linux"):
                    sock.setsockopt(socket.IPPROTO_IP, IP_RECVERR, 1)
                selector.register(sock, selectors.EVENT_READ, i)
        except OSError as exc:
            selector.close()
            self._close_sockets()
            raise ServeError(
                f"cannot bind UDP {self.host}:{port} ({exc.strerror}); "
                "another `cfswarm sim serve` may be running: stop it or pick another --base-port"
            ) from None
        self._selector = selector
        with self.lock:
            self.swarm.step(STEP_S)  # the first step loads the compiled loop: done before any client waits on it
        self._stop.clear()
        self._thread = threading.Thread(target=self._serve, name="cfswarm-sim-serve", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and release the ports and the swarm's second thread; safe to call twice."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(STOP_WAIT_S)
            self._thread = None
        with self.lock:  # not while a step the serving thread began (if its join timed out) still runs
            self.swarm.close()
        if self._selector is not None:
            self._selector.close()
            self._selector = None
        self._close_sockets()

    def _close_sockets(self) -> None:
        for sock in self._sockets:
            sock.close()
        self._sockets = []

    def __enter__(self) -> "Server":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def wait(self, timeout_s: float | None = None) -> None:
        """Block until the server stops (Ctrl-C in `cfswarm sim serve`); re-raises a failure of the serving thread."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while self.running and (deadline is None or time.monotonic() < deadline):
            self._stop.wait(0.2)
        if self._failure is not None:
            raise ServeError(f"the simulated swarm stopped: {self._failure}") from self._failure

    # ---------------------------------------------------------------- the serving thread

    def _serve(self) -> None:
        try:
            self._loop()
        except Exception as exc:  # a sim failure must stop the drones visibly, not leave a silent port
            logger.exception("emulated firmware stopped")
            self._failure = exc
            self._stop.set()

    def _loop(self) -> None:
        wall_start = time.monotonic()
        sim_start = float(self.swarm.t)
        next_step = wall_start + STEP_S
        while not self._stop.is_set():
            due = [t for t in (self._uplink.next_due(), self._downlink.next_due()) if t is not None]
            timeout = max(0.0, min([next_step, *due]) - time.monotonic())
            for key, _ in self._selector.select(timeout):
                self._drain(key.fileobj, key.data)
            now = time.monotonic()
            self._release_delayed(now)
            if now < next_step:
                continue
            with self.lock:
                behind = sim_start + (now - wall_start) - float(self.swarm.t)
                if behind > MAX_STEP_S:
                    self.slips += 1
                    sim_start -= behind - STEP_S
                    behind = STEP_S
                packets = []
                # Whole 10 ms steps, each followed by the log blocks due then: data sampled on the firmware's timer grid.
                for _ in range(int(behind / STEP_S + 1e-9)):
                    self.swarm.step(STEP_S)
                    packets.extend(self.firmware.log_packets())
            for drone, datagram in packets:
                self._send(drone, datagram)
            next_step += STEP_S
            if next_step < now:
                next_step = now + STEP_S

    def _refused(self, drone: int) -> None:
        """The kernel answered datagrams of this drone's socket with port unreachable; forget a client that went away.

        A Crazyradio polls the drone while cflib's link is open, so the firmware's radio-activity
        timeout fires only when the client is gone. cflib's UDP driver sends nothing while idle, so
        silence proves nothing here; a datagram refused at the client's address does, and then the
        firmware resets its log subsystem (log.c logReset) as on a lost radio link. The error queue
        names the refused address, so an old client's late error never costs a new client its blocks.
        """
        sock = self._sockets[drone]
        refused = set()
        while True:
            try:
                _, _, _, address = sock.recvmsg(64, 512, socket.MSG_ERRQUEUE)
            except OSError:
                break
            refused.add(address)
        if self.clients[drone] is None or self.clients[drone] not in refused:
            return
        with self.lock:
            self.firmware.link_lost(drone)
        self.clients[drone] = None
        self.links_lost[drone] += 1

    def _drain(self, sock: socket.socket, drone: int) -> None:
        link_up = self.swarm.link_up
        for _ in range(DRAIN_LIMIT):
            try:
                datagram, address = sock.recvfrom(64)
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:
                if exc.errno in (errno.ECONNREFUSED, errno.ECONNRESET):
                    self._refused(drone)
                    continue
                raise
            self.received[drone] += 1
            if not link_up[drone]:
                self.link_down_drops[drone] += 1
                continue
            if datagram == SCAN_PROBE and self.clients[drone] not in (None, address):
                self._answer_probe(drone, address, datagram)
                continue
            if self.clients[drone] is not None and address != self.clients[drone]:
                with self.lock:
                    self.firmware.link_lost(drone)  # a new UDP peer is a new link: the old one's blocks go
            self.clients[drone] = address
            if self.radio is not None and not self._radio_carries(drone, datagram, up=True):
                continue
            if _is_setpoint(datagram) and not self._setpoint_delivered(drone):
                self.radio_drops[drone] += 1
                continue
            if self._uplink.latency_s > 0.0 and _is_setpoint(datagram):
                self._uplink.put(time.monotonic(), (drone, datagram))
                continue
            self._deliver(drone, datagram)

    def _answer_probe(self, drone: int, address: tuple[str, int], datagram: bytes) -> None:
        """Answer a scan's probe at its own address; the drone's link, log blocks and console stay with its client."""
        with self.lock:
            replies = self.firmware.router.route(drone, datagram)
        for reply in replies:
            try:
                self._sockets[drone].sendto(reply, address)
            except OSError:
                self.send_errors[drone] += 1

    def _deliver(self, drone: int, datagram: bytes) -> None:
        with self.lock:
            replies = self.firmware.receive(drone, datagram)
        for reply in replies:
            self._send(drone, reply)

    def _radio_carries(self, drone: int, datagram: bytes, up: bool) -> bool:
        """Spend the radio's exchange on a datagram; False when a setpoint or log packet found no room and is lost.

        TOC, param and other replies always pass (cflib's UDP link never retransmits them), spending
        an exchange when there is one.
        """
        t = float(self.swarm.t)
        carried = self.radio.uplink(drone, t) if up else self.radio.downlink(drone, t)
        if carried or not (_is_setpoint(datagram) if up else _is_log_data(datagram)):
            return True
        self.radio_overflows[drone] += 1
        return False

    def _setpoint_delivered(self, drone: int) -> bool:
        """The radio fault plan's setpoint loss, drawn from the swarm's seeded fault generator."""
        mask = np.zeros(self.n_agents, dtype=bool)
        mask[drone] = True
        with self.lock:
            return bool(self.swarm.faults.setpoints_delivered(mask)[drone])

    def _release_delayed(self, now: float) -> None:
        """Hand over the datagrams whose simulated radio latency has passed, both ways."""
        for drone, datagram in self._uplink.pop_due(now):
            self._deliver(drone, datagram)
        for drone, datagram in self._downlink.pop_due(now):
            self._transmit(drone, datagram)

    def _send(self, drone: int, datagram: bytes) -> None:
        """A datagram to the drone's client through the fault plan: log data may be lost and is delayed.

        Loss and latency apply to the two streams, setpoints and log data, as in the in-process
        transport: cflib's UDP link never retransmits, so a lost TOC or param reply would hang it.
        """
        if self.radio is not None and not self._radio_carries(drone, datagram, up=False):
            return
        if self._telemetry_loss > 0.0 and _is_log_data(datagram):
            with self.lock:
                received = self.swarm.faults.telemetry_received()[drone]
            if not received:
                self.radio_drops[drone] += 1
                return
        if self._downlink.latency_s > 0.0 and _is_log_data(datagram):
            self._downlink.put(time.monotonic(), (drone, datagram))
            return
        self._transmit(drone, datagram)

    def _transmit(self, drone: int, datagram: bytes) -> None:
        address = self.clients[drone]
        if address is None:
            return
        try:
            self._sockets[drone].sendto(datagram, address)
            self.sent[drone] += 1
        except OSError as exc:
            self.send_errors[drone] += 1
            if exc.errno in (errno.ECONNREFUSED, errno.ECONNRESET):
                self._refused(drone)


def _is_setpoint(datagram: bytes) -> bool:
    """Generic (port 7, channel 0) and legacy RPYT (port 3) setpoints: the streams a lossy radio thins out."""
    if not datagram:
        return False
    port, channel = datagram[0] >> 4, datagram[0] & 0x03
    return port == crtp.PORT_COMMANDER_GENERIC and channel == 0 or port == crtp.PORT_COMMANDER


def _is_log_data(datagram: bytes) -> bool:
    """Log data packets (port 5, channel 2), the telemetry stream."""
    return bool(datagram) and datagram[0] >> 4 == crtp.PORT_LOG and datagram[0] & 0x03 == 2


def serve(
    n_agents: int,
    base_port: int = DEFAULT_BASE_PORT,
    mission_starts: np.ndarray | None = None,
    config: SimConfig | None = None,
    host: str = DEFAULT_HOST,
    anchors: AnchorLayout | None = None,
) -> Server:
    """A Server of n_agents emulated Crazyflies (not started); mission_starts: (N, 3) resting positions or None."""
    from sim.swarm import CrazyflieSwarm

    if n_agents < 1:
        raise ServeError(f"--agents must be at least 1, got {n_agents}")
    if base_port < 1 or base_port + n_agents - 1 > 65535:
        raise ServeError(f"ports {base_port}..{base_port + n_agents - 1} are not valid UDP ports; pick another --base-port")
    config = config if config is not None else SimConfig()
    starts = default_starts(n_agents) if mission_starts is None else np.asarray(mission_starts, dtype=float)
    if starts.shape != (n_agents, 3):
        raise ServeError(f"the mission has {starts.shape[0]} start positions for {n_agents} agents; make --agents match")
    anchors = anchors if anchors is not None else load_anchors()
    swarm = CrazyflieSwarm(
        n_agents,
        starts,
        np.random.default_rng(config.seed),
        anchors,
        config.faults,
        config.lps_noise,
        config.imu_noise,
    )
    return Server(swarm, n_agents, base_port, host, _radio_capacity(config, n_agents))


def _radio_capacity(config: SimConfig, n_agents: int) -> RadioCapacity | None:
    """With [sim] radio_budget: the exchanges a second one Crazyradio gives these drones (every switch between two
    drones' addresses costs a setting change), from firmware_params/radio.yaml."""
    if not config.radio_budget:
        return None
    from firmware_params.radio import load_radio_params

    radio = load_radio_params()
    exchange_s = radio.exchange_s + (radio.setting_change_s if n_agents > 1 else 0.0)
    return RadioCapacity(1.0 / exchange_s, n_agents)


def main(
    argv: Sequence[str] | None = None,
    mission_starts: np.ndarray | None = None,
    config: SimConfig | None = None,
    anchors: AnchorLayout | None = None,
) -> int:
    """`cfswarm sim serve --agents N [--base-port P] [--host H]`: serve until Ctrl-C; the exit code.

    The CLI resolves --mission FILE (cfswarm's mission loader is not imported by sim) and
    passes its starts (N, 3), SimConfig and anchor layout here (None: the default arena).
    """
    parser = argparse.ArgumentParser(prog="cfswarm sim serve", description="Serve emulated Crazyflies over UDP for cflib")
    parser.add_argument("--agents", type=int, required=mission_starts is None, default=None)
    parser.add_argument("--base-port", type=int, default=DEFAULT_BASE_PORT)
    parser.add_argument("--host", default=DEFAULT_HOST, help="address to bind (default 127.0.0.1, loopback only)")
    args = parser.parse_args(argv)
    n_agents = args.agents if args.agents is not None else int(np.asarray(mission_starts).shape[0])
    try:
        server = serve(n_agents, args.base_port, mission_starts, config, args.host, anchors).start()
    except ServeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"serving {n_agents} emulated Crazyflie(s): {', '.join(server.uris)}  (Ctrl-C to stop)", flush=True)
    try:
        server.wait()
    except KeyboardInterrupt:
        pass
    except ServeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        server.stop()
        print(
            f"served {int(server.received.sum())} datagrams, sent {int(server.sent.sum())}, "
            f"dropped {int(server.dropped.sum())} malformed or unexpected, fell behind real time {server.slips} times"
        )
    return 0
