"""One drone's cflib link: connect with a deadline, log blocks into the shared Telemetry, raw packets out, bounded close."""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from pathlib import Path

from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig
from cflib.crtp.crtpstack import CRTPPacket

from cfswarm.cflib_backend.telemetry import Telemetry
from cfswarm.cflib_backend.toc_cache import use_toc_cache

logger = logging.getLogger(__name__)

PORT_COMMANDER_GENERIC = 7
CHANNEL_SETPOINT = 0
MILLI = 1000.0
STATE_VARIABLES = (  # 18 of the 26 bytes a log packet carries; one packet keeps position and velocity coherent
    ("stateEstimateZ.x", "stateEstimateZ.y", "stateEstimateZ.z"),
    ("stateEstimateZ.vx", "stateEstimateZ.vy", "stateEstimateZ.vz"),
    "pm.vbat",
    "supervisor.info",
)
VARIANCE_VARIABLES = ("kalman.varX", "kalman.varY", "kalman.varZ")  # position; the firmware's varPX.. are body velocity
CLOSE_WAIT_S = 3.0


class DroneLink:
    """cflib's Crazyflie for drone `index` at `uri`, with connection state kept as explicit events."""

    def __init__(self, index: int, uri: str, cache_dir: Path | None, telemetry: Telemetry):
        self.index = index
        self.uri = uri
        self.telemetry = telemetry
        self.cf = Crazyflie()  # no ro_cache/rw_cache: cflib's TocCache evals its files; cfswarm's own cache instead
        if cache_dir is not None:
            use_toc_cache(self.cf, cache_dir)
        self.fully_connected = threading.Event()
        self.finished = threading.Event()  # connected or failed: the connect wait can end
        self.failure: str | None = None
        self.lost = threading.Event()
        self.first_state = threading.Event()  # the state log block delivered its first packet
        self._log_configs: list[LogConfig] = []
        self.cf.fully_connected.add_callback(self._on_fully_connected)
        self.cf.connection_failed.add_callback(self._on_failed)
        self.cf.connection_lost.add_callback(self._on_lost)
        self.cf.disconnected_link_error.add_callback(self._on_lost)
        self.cf.link_statistics.latency_updated.add_callback(self._on_latency)

    def _on_fully_connected(self, uri: str) -> None:
        self.fully_connected.set()
        self.finished.set()

    def _on_failed(self, uri: str, message: str) -> None:
        self.failure = " ".join(str(message).split())
        self.finished.set()

    def _on_lost(self, uri: str, message: str) -> None:
        logger.error("link to drone %d (%s) lost: %s", self.index, uri, " ".join(str(message).split()))
        self.lost.set()
        self.telemetry.record_lost(self.index)

    def _on_latency(self, latency_p95_ms: float) -> None:
        self.telemetry.record_latency(self.index, float(latency_p95_ms))

    def open(self) -> None:
        """Start cflib's connect sequence (TOCs from the cache when their CRC matches, then every param value)."""
        self.cf.open_link(self.uri)

    def send_payload(self, port: int, channel: int, payload: bytes) -> None:
        """Send one CRTP packet (header from port/channel) over this drone's link."""
        packet = CRTPPacket()
        packet.set_header(port, channel)
        packet.data = payload
        self.cf.send_packet(packet)

    def start_logging(self, state_period_ms: int, variance_period_ms: int) -> None:
        """Create and start the state block (stateEstimateZ, pm.vbat, supervisor.info) and the Kalman variance block."""
        state = LogConfig(name="cfswarm_state", period_in_ms=state_period_ms)
        for entry in STATE_VARIABLES:
            for name in (entry,) if isinstance(entry, str) else entry:
                state.add_variable(name)
        variance = LogConfig(name="cfswarm_variance", period_in_ms=variance_period_ms)
        for name in VARIANCE_VARIABLES:
            variance.add_variable(name)
        state.data_received_cb.add_callback(self._on_state)
        variance.data_received_cb.add_callback(self._on_variance)
        for config in (state, variance):
            self.cf.log.add_config(config)  # raises KeyError/AttributeError for names missing from the TOC
            self._log_configs.append(config)
            config.start()

    def _on_state(self, timestamp: int, data: dict, config: LogConfig) -> None:
        position = tuple(data[name] / MILLI for name in STATE_VARIABLES[0])
        velocity = tuple(data[name] / MILLI for name in STATE_VARIABLES[1])
        self.telemetry.record_state(self.index, timestamp, position, velocity, data["pm.vbat"], int(data["supervisor.info"]))
        self.first_state.set()

    def _on_variance(self, timestamp: int, data: dict, config: LogConfig) -> None:
        self.telemetry.record_variance(self.index, tuple(data[name] for name in VARIANCE_VARIABLES))

    def close(self) -> None:
        """Close the link (cflib's close can take a second: its receive thread polls with a 1 s timeout)."""
        try:
            # Stop the ping thread first: a ping on a closing socket makes cflib join that thread from itself.
            self.cf.link_statistics.stop()
            self.cf.close_link()
        except Exception:  # closing a broken link must not stop the others from closing
            logger.exception("closing drone %d (%s) failed", self.index, self.uri)


def run_on_links(links: list[DroneLink], action: Callable[[DroneLink], None], wait_s: float, what: str) -> list[DroneLink]:
    """action(link) for every link at once, each in a daemon thread; the links whose action did not end in wait_s.

    cflib can deadlock inside send_packet when a link dies (its error path joins the ping thread,
    which waits for the send lock), so nothing that must finish, like a landing, runs on the caller's thread.
    """
    threads = []
    for link in links:
        thread = threading.Thread(target=action, args=(link,), name=f"cfswarm-{what}-{link.index}", daemon=True)
        thread.start()
        threads.append((link, thread))
    deadline = time.monotonic() + wait_s
    for _, thread in threads:
        thread.join(max(0.0, deadline - time.monotonic()))
    stuck = [link for link, thread in threads if thread.is_alive()]
    for link in stuck:
        logger.error("drone %d (%s): %s did not finish within %.1f s", link.index, link.uri, what, wait_s)
    return stuck


def close_all(links: list[DroneLink], wait_s: float = CLOSE_WAIT_S) -> list[DroneLink]:
    """Close every link in parallel, waiting at most wait_s in total; the links that did not close in time."""
    return run_on_links(links, DroneLink.close, wait_s, "close")
