"""The real backend: N Crazyflies (radio, USB, serial or UDP-emulated) through Bitcraze's cflib.

Connects in parallel with a TOC cache and a deadline, configures and verifies params and LPS
anchors, streams full-state setpoints at the mission rate and takes off and lands with the
high-level commander. land() and emergency_stop() never raise and never hang for one bad drone.
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cfswarm.cflib_backend.configure import verify_anchors, write_anchors, write_params
from cfswarm.cflib_backend.link import DroneLink, close_all, run_on_links
from cfswarm.cflib_backend.setpoints import encode_full_state
from cfswarm.cflib_backend.streamer import CANCEL_WAIT_S, SetpointStreamer
from cfswarm.cflib_backend.telemetry import Telemetry
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.transport import Transport, TransportError
from firmware_params import AnchorLayout

logger = logging.getLogger(__name__)

LOG_PERIOD_UNIT_MS = 10
MAX_LOG_PERIOD_MS = 2540  # cflib: period/10 must stay below 255
VARIANCE_PERIOD_MS = 100
STALE_PERIODS = 5  # a state older than this many log periods (and at least STALE_MIN_S) is invalid
STALE_MIN_S = 0.1
ESTIMATOR_RESET_HOLD_S = 0.1  # cflib's reset_estimator: write 1, wait, write 0
CONFIGURE_TIMEOUT_S = 10.0
LOGGING_START_TIMEOUT_S = 5.0
COMMAND_WAIT_S = 2.0  # land/emergency stop: the longest the caller waits for all drones together

_drivers_lock = threading.Lock()
_drivers_ready = False


def default_cache_dir() -> Path:
    """~/.cache/cfswarm/toc (or $XDG_CACHE_HOME/cfswarm/toc): the TOC cache (cflib_toc_cache), keyed by TOC kind and CRC."""
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "cfswarm" / "toc"


def init_cflib_drivers() -> None:
    """cflib.crtp.init_drivers() once per process (it appends drivers on every call); serial included."""
    global _drivers_ready
    import cflib.crtp

    with _drivers_lock:
        if not _drivers_ready:
            cflib.crtp.init_drivers(enable_serial_driver=True)
            _drivers_ready = True


def log_period_ms(rate_hz: float) -> int:
    """The state log period for a mission rate: a multiple of 10 ms between 10 and 2540 ms."""
    period = int(round(1000.0 / rate_hz / LOG_PERIOD_UNIT_MS)) * LOG_PERIOD_UNIT_MS
    return int(min(max(period, LOG_PERIOD_UNIT_MS), MAX_LOG_PERIOD_MS))


class CflibTransport(Transport):
    """N drones at `uris` over cflib; `rate_hz` is the mission rate (state log rate and advance() tick)."""

    is_simulated = False

    def __init__(self, uris: list[str], connect_timeout_s: float = 10.0, cache_dir: Path | str | None = None, rate_hz: float = 20.0):
        if not uris:
            raise TransportError("no drone URIs given; pass --uris URI,URI,...")
        if len(set(uris)) != len(uris):
            raise TransportError("the same URI appears twice in --uris; each drone needs its own")
        if not rate_hz > 0:
            raise TransportError(f"mission rate must be positive, got {rate_hz} Hz")
        self.uris = list(uris)
        self.n_agents = len(uris)
        self.connect_timeout_s = connect_timeout_s
        self.cache_dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()
        self.rate_hz = rate_hz
        self.state_period_ms = log_period_ms(rate_hz)
        self.telemetry = Telemetry(self.n_agents, self.state_period_ms)
        self.links: list[DroneLink] = []
        self.streamer: SetpointStreamer | None = None
        self._t0: float | None = None
        self._deadline: float | None = None
        self._closed = False

    # ---------------------------------------------------------------- connect and configure

    def connect(self, timeout_s: float | None = None) -> None:
        """Open all links at once; wait (bounded) until every drone sent its TOCs, its param values and a first state."""
        timeout_s = self.connect_timeout_s if timeout_s is None else timeout_s
        encode_full_state(References.hold(np.zeros((self.n_agents, 3))))  # its kernel loads now, not at the first send
        init_cflib_drivers()
        self.links = [DroneLink(i, uri, self.cache_dir, self.telemetry) for i, uri in enumerate(self.uris)]
        deadline = time.monotonic() + timeout_s
        for link in self.links:
            link.open()
        for link in self.links:
            link.finished.wait(max(0.0, deadline - time.monotonic()))
        failed = [link for link in self.links if not link.fully_connected.is_set()]
        if failed:
            reasons = "; ".join(
                f"drone {link.index} ({link.uri}): "
                + (link.failure if link.failure else f"no complete answer within {timeout_s:g} s")
                for link in failed
            )
            self._shutdown_links()
            raise TransportError(f"could not connect to {len(failed)} of {self.n_agents} drones: {reasons}; "
                                 "check they are powered and the URIs are right")
        try:
            for link in self.links:
                link.start_logging(self.state_period_ms, VARIANCE_PERIOD_MS)
        except (KeyError, AttributeError) as exc:
            self._shutdown_links()
            raise TransportError(f"the drone's log TOC lacks what cfswarm needs ({exc}); update the firmware") from None
        deadline = time.monotonic() + LOGGING_START_TIMEOUT_S
        for link in self.links:
            if not link.first_state.wait(max(0.0, deadline - time.monotonic())):
                self._shutdown_links()
                raise TransportError(f"drone {link.index} ({link.uri}) sends no state log; reconnect, or reboot the drone")
        self.streamer = SetpointStreamer()
        self._t0 = time.monotonic()
        self._deadline = self._t0

    def _require_connected(self) -> None:
        if not self.links or self._t0 is None:
            raise TransportError("not connected; call connect() first")

    def configure(self, params: Mapping[str, float], anchors: AnchorLayout | None) -> None:
        """Write params (verified by read-back) and anchors (verified in LOCO2 memory), then reset the Kalman filter."""
        self._require_connected()
        write_params(self.links, params, CONFIGURE_TIMEOUT_S)
        if anchors is not None:
            write_anchors(self.links, anchors)
            verify_anchors(self.links, anchors, CONFIGURE_TIMEOUT_S)
        self.reset_estimator()

    def reset_estimator(self) -> None:
        """kalman.resetEstimation 1 then 0 on every drone; only variance samples after the reset count."""
        for link in self.links:
            link.cf.param.set_value("kalman.resetEstimation", "1")
        time.sleep(ESTIMATOR_RESET_HOLD_S)
        for link in self.links:
            link.cf.param.set_value("kalman.resetEstimation", "0")
        self.telemetry.clear_variance()

    def estimator_converged(self) -> np.ndarray:
        """(N,) True where the last 10 Kalman position variances (10 Hz) vary by less than 0.001 (cflib's criterion)."""
        return self.telemetry.converged()

    # ---------------------------------------------------------------- flight

    def _selected(self, mask: np.ndarray | None) -> list[DroneLink]:
        if mask is None:
            return list(self.links)
        chosen = np.asarray(mask, dtype=bool)
        return [link for link in self.links if chosen[link.index]]

    def takeoff(self, height_m: float, duration_s: float) -> None:
        """Notify-setpoint-stop, then high-level takeoff of every drone to height_m over duration_s (yaw 0); returns at once.

        The notify first: cflib's close of an earlier link sends a zero setpoint, which holds the
        low-level priority (firmware commander.c) and would make the planner's takeoff fly nothing.
        """
        self._require_connected()

        def takeoff_one(link: DroneLink) -> None:
            link.cf.commander.send_notify_setpoint_stop()
            link.cf.high_level_commander.takeoff(height_m, duration_s)

        stuck = run_on_links(self.links, takeoff_one, COMMAND_WAIT_S, "takeoff")
        if stuck:
            raise TransportError(f"takeoff could not be sent to drones {[link.index for link in stuck]}; landing the rest")

    def land(self, duration_s: float, mask: np.ndarray | None = None) -> None:
        """Notify-setpoint-stop, then high-level land to the floor; a drone that cannot be told is emergency-stopped.

        Every drone is handled in its own thread with one bounded wait, so a dead link can
        neither raise here nor hang the caller.
        """
        self._stop_streaming()

        def land_one(link: DroneLink) -> None:
            try:
                if link.lost.is_set():
                    raise TransportError("link lost")
                link.cf.commander.send_notify_setpoint_stop()
                link.cf.high_level_commander.land(0.0, duration_s)
            except Exception as exc:  # one bad drone must not keep the others in the air
                logger.error("drone %d (%s) cannot be landed (%s); emergency stop", link.index, link.uri, exc)
                self._stop_one(link)

        run_on_links(self._selected(mask), land_one, COMMAND_WAIT_S, "land")

    @property
    def stale_s(self) -> float:
        """Age beyond which a drone's state is invalid: five log periods, at least 0.1 s."""
        return max(STALE_MIN_S, STALE_PERIODS * self.state_period_ms / 1000.0)

    def states(self) -> SwarmState:
        """The latest logged estimates; invalid where stale (older than stale_s), non-finite or the link is lost."""
        position, velocity, age, _ = self.telemetry.snapshot()
        lost, _ = self.telemetry.links()
        valid = np.isfinite(position).all(axis=1) & np.isfinite(velocity).all(axis=1) & (age < self.stale_s) & ~lost
        return SwarmState(t=self.time, positions=position, velocities=velocity, valid=valid, age=age)

    def send(self, references: References, mask: np.ndarray | None = None) -> None:
        """One full-state setpoint per selected drone (position, velocity, acceleration; yaw 0, zero body rates)."""
        if references.n_agents != self.n_agents:
            raise TransportError(f"references for {references.n_agents} drones sent to a swarm of {self.n_agents}")
        finite = (
            np.isfinite(references.position).all(axis=1)
            & np.isfinite(references.velocity).all(axis=1)
            & np.isfinite(references.acceleration).all(axis=1)
        )
        if not finite.all():
            raise TransportError(f"non-finite reference for drones {np.flatnonzero(~finite).tolist()}; nothing sent")
        self._require_connected()
        payloads = encode_full_state(references)
        self.streamer.submit([(link, payloads[link.index]) for link in self._selected(mask)])

    def flying(self) -> np.ndarray:
        """(N,) supervisor.info 'flying' bit from the latest state packet."""
        return self.telemetry.flying()

    def health(self) -> LinkHealth:
        """Battery (pm.vbat), link up, cflib's echo latency p95, downlink loss from log timestamps.

        A state that is merely late shows in states().valid and .age, which the ground station's
        safety weighs against its own stale_timeout_s; link_ok is the link itself.
        """
        _, _, _, battery = self.telemetry.snapshot()
        lost, latency_s = self.telemetry.links()
        link_ok = ~lost
        return LinkHealth(battery_v=battery, link_ok=link_ok, latency_p95_s=latency_s, packet_loss=self.telemetry.packet_loss())

    @property
    def time(self) -> float:
        """Seconds since connect() finished (monotonic wall clock)."""
        return 0.0 if self._t0 is None else time.monotonic() - self._t0

    def advance(self, dt: float) -> float:
        """Sleep until the next tick deadline (dt after the previous one); a late tick resets the schedule."""
        self._require_connected()
        self._deadline += dt
        now = time.monotonic()
        if self._deadline > now:
            time.sleep(self._deadline - now)
        elif now - self._deadline > dt:
            self._deadline = now  # more than a tick late: do not try to catch up with a burst
        return self.time

    def emergency_stop(self, mask: np.ndarray | None = None) -> None:
        """Supervisor emergency stop (latching) to every selected drone still reachable; never raises or hangs."""
        self._stop_streaming()
        run_on_links(self._selected(mask), self._stop_one, COMMAND_WAIT_S, "emergency stop")

    def _stop_streaming(self) -> None:
        """No setpoint may follow a landing or stop: drop the unsent batch, wait for the one in flight."""
        if self.streamer is not None and not self.streamer.cancel():
            logger.warning("a setpoint batch was still being sent after %.1f s", CANCEL_WAIT_S)

    def _stop_one(self, link: DroneLink) -> None:
        try:
            link.cf.supervisor.send_emergency_stop()
        except Exception as exc:  # the link itself is gone; nothing more can reach this drone
            logger.error("emergency stop could not reach drone %d (%s): %s", link.index, link.uri, exc)

    def close(self) -> None:
        """Close every link in parallel with a bounded wait; safe to call twice."""
        if self._closed:
            return
        self._closed = True
        self._shutdown_links()

    def _shutdown_links(self) -> None:
        if self.streamer is not None:
            self.streamer.close()
            self.streamer = None
        stuck = close_all(self.links)
        for link in stuck:
            logger.warning("drone %d (%s) did not close its link in time", link.index, link.uri)
        self.links = []
        self._t0 = None
