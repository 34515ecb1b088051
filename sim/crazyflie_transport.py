"""CrazyflieTransport: the simulated Crazyflie swarm (sim.swarm) behind cfswarm's Transport interface, in process.

It talks to the simulated firmware as the cflib backend talks to real drones: params written
and read back, anchor positions sent as LPP packets, the Kalman filter reset, high-level takeoff
and land, full-state setpoints quantised as on the wire (mm, mm/s, mm/s^2). The fault plan's
radio faults apply here: setpoints and telemetry are lost with their probabilities and delayed
by the latency. `advance` steps the 1 kHz lockstep simulation; with realtime=True it also waits
for the wall clock.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Mapping

import numpy as np

from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.transport import Transport, TransportError
from firmware_params import AnchorLayout
from sim.faults import DelayLine
from sim.params import ParamError
from sim.control_stack.supervisor import BIT_FLYING
from sim.swarm import CrazyflieSwarm
from sim.wire import KEPT_POSITION, KEPT_VELOCITY, POSITION, TRUTH, VELOCITY, quantise_full_state

CONVERGED_VARIANCE_SPREAD = 0.001  # cflib reset_estimator: max - min of 10 samples below this
CONVERGENCE_SAMPLES = 10
CONVERGENCE_SAMPLE_PERIOD_S = 0.1
RESET_SETTLE_S = 0.1  # cflib reset_estimator writes 1, waits 0.1 s, writes 0
FLOAT32_RTOL = 1e-6
TELEMETRY_PERIOD_S = 0.01  # the estimate streams at 100 Hz
STALE_S = 0.1  # telemetry older than this is not valid


class CrazyflieTransport(Transport):
    """N simulated Crazyflie 2.1 (starts (N,3) resting positions) with LPS; anchors None means the default arena."""

    is_simulated = True

    def __init__(self, config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool):
        starts = np.asarray(starts, dtype=float)
        self.config = config
        self.n_agents = int(starts.shape[0])
        self.realtime = realtime
        self.rng = np.random.default_rng(config.seed)
        self.swarm = CrazyflieSwarm(
            self.n_agents, starts, self.rng, anchors, config.faults, lps_noise=config.lps_noise, imu_noise=config.imu_noise
        )
        self._uplink = DelayLine(config.faults.latency_s)
        self._radio_faults = config.faults.latency_s > 0 or config.faults.telemetry_loss > 0
        self._uplink_faults = config.faults.latency_s > 0 or config.faults.setpoint_loss > 0
        self._finite = np.empty(self.n_agents, dtype=bool)
        self._downlink: deque[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = deque()
        self._last_state = (np.full((self.n_agents, 3), np.nan), np.full((self.n_agents, 3), np.nan))
        self._last_received = np.full(self.n_agents, -np.inf)
        self._sent = np.zeros(self.n_agents)
        self._dropped = np.zeros(self.n_agents)
        self._variance_history: list[np.ndarray] = []
        self._next_variance_sample = 0.0
        self._all = np.ones(self.n_agents, dtype=bool)
        self._connected = False
        self._closed = False
        self._wall_start: float | None = None
        self._snapshot(self.swarm.t)

    # ----- connection and configuration ---------------------------------------------------------

    def connect(self, timeout_s: float = 10.0) -> None:
        """Open every link; TransportError naming the drones whose link is already lost."""
        down = np.flatnonzero(~self.swarm.link_up)
        if down.size:
            raise TransportError(f"drones {down.tolist()} did not answer within {timeout_s:.1f} s; check their power and radio")
        self._connected = True

    def configure(self, params: Mapping[str, float], anchors: AnchorLayout | None) -> None:
        """Write each param to every drone and read it back, send anchor positions, then reset the estimators."""
        self._require_connected()
        store = self.swarm.params
        for name, value in params.items():
            try:
                spec = store.spec(name)
                for i in range(self.n_agents):
                    store.set(i, name, value)
                    read = store.get(i, name)
                    if not np.isclose(read, value, rtol=FLOAT32_RTOL, atol=0.0 if not spec.is_float else 1e-7):
                        raise TransportError(f"param {name}: wrote {value} to drone {i} but read back {read}; check its type and range")
            except ParamError as exc:
                raise TransportError(f"param {name} refused: {exc}") from None
        if anchors is not None:
            for anchor_id, position in zip(anchors.ids, anchors.positions):
                for i in range(self.n_agents):
                    self.swarm.set_anchor_position(i, int(anchor_id), *map(float, position))
        for i in range(self.n_agents):
            store.set(i, "kalman.resetEstimation", 1)
        self.advance(RESET_SETTLE_S)
        for i in range(self.n_agents):
            store.set(i, "kalman.resetEstimation", 0)
        self._variance_history.clear()

    def estimator_converged(self) -> np.ndarray:
        """(N,) True where the last 10 Kalman position variances (0.1 s apart) vary by less than 0.001 (cflib's rule)."""
        if len(self._variance_history) < CONVERGENCE_SAMPLES:
            return np.zeros(self.n_agents, dtype=bool)
        history = np.stack(self._variance_history[-CONVERGENCE_SAMPLES:])  # (10, N, 3)
        spread = history.max(axis=0) - history.min(axis=0)
        return np.all(spread < CONVERGED_VARIANCE_SPREAD, axis=1) & self.swarm.link_up

    def health(self) -> LinkHealth:
        """pm.vbat as the last telemetry reported it, link state, configured latency and measured setpoint loss."""
        link_ok = self.swarm.link_up.copy()
        battery = np.where(link_ok, self.swarm.vbat, np.nan)
        loss = np.divide(self._dropped, self._sent, out=np.zeros(self.n_agents), where=self._sent > 0)
        return LinkHealth(battery, link_ok, np.full(self.n_agents, self.config.faults.latency_s), loss)

    # ----- flight -------------------------------------------------------------------------------

    def takeoff(self, height_m: float, duration_s: float) -> None:
        """High-level takeoff of every drone (current yaw); TransportError naming drones that refused."""
        self._require_connected()
        codes = [self.swarm.hl_takeoff(i, height_m, 0.0, True, duration_s) for i in range(self.n_agents)]
        refused = [i for i, code in enumerate(codes) if code not in (0, None)]
        if refused:
            raise TransportError(f"drones {refused} refused takeoff (codes {[codes[i] for i in refused]}); are they locked or already flying?")

    def land(self, duration_s: float, mask: np.ndarray | None = None) -> None:
        """Notify-setpoint-stop, then high-level land to the floor; a drone that refuses is emergency-stopped."""
        for i in np.flatnonzero(self._mask(mask)):
            self.swarm.notify_setpoint_stop(int(i))
            code = self.swarm.hl_land(int(i), 0.0, 0.0, True, duration_s)
            if code not in (0, None):
                self.swarm.emergency_stop(int(i))

    def states(self) -> SwarmState:
        """The latest telemetry: onboard estimate (positions, velocities), truth (true_positions, true_attitudes), age per drone.

        A drone's row is the newest estimate that came through the radio (telemetry loss, latency);
        valid is False where the link is down or that estimate is older than STALE_S. Without
        telemetry faults the estimate is read as it is now (age 0).
        """
        t = self.swarm.t
        position, velocity = self._last_state
        if self._radio_faults:
            horizon = t - self.config.faults.latency_s + 1e-12
            while self._downlink and self._downlink[0][0] <= horizon:
                stamp, received, sample_position, sample_velocity = self._downlink.popleft()
                position[received] = sample_position[received]
                velocity[received] = sample_velocity[received]
                self._last_received[received] = stamp
        else:
            block, live, everyone = self.swarm.telemetry()
            if everyone:
                self._last_state = (block[KEPT_POSITION], block[KEPT_VELOCITY])
                self._last_received.fill(t)
                return SwarmState(t, block[POSITION], block[VELOCITY], live, true_positions=block[TRUTH],
                                  age=np.zeros(self.n_agents), true_attitudes=np.array(self.swarm.truth_quaternion))
            live = self.swarm.link_up
            position[live] = block[POSITION][live]
            velocity[live] = block[VELOCITY][live]
            self._last_received[live] = t
        age = t - self._last_received
        valid = self.swarm.link_up & np.isfinite(position).all(axis=1) & (age <= STALE_S + self.config.faults.latency_s)
        return SwarmState(
            t=t,
            positions=position.copy(),
            velocities=velocity.copy(),
            valid=valid,
            true_positions=np.array(self.swarm.truth_position),
            age=age,
            true_attitudes=np.array(self.swarm.truth_quaternion),
        )

    def send(self, references: References, mask: np.ndarray | None = None) -> None:
        """Full-state setpoints (quantised as on the wire) to the drones in mask, through the radio's loss and latency."""
        if references.n_agents != self.n_agents:
            raise TransportError(f"references for {references.n_agents} drones sent to a swarm of {self.n_agents}")
        position = np.ascontiguousarray(references.position, dtype=float)
        velocity = np.ascontiguousarray(references.velocity, dtype=float)
        acceleration = np.ascontiguousarray(references.acceleration, dtype=float)
        mask = self._mask(mask)
        if not self._uplink_faults:  # straight to the commanders, quantised in the same call
            if not self.swarm.send_full_state_quantised(mask, position, velocity, acceleration, self._finite):
                raise self._non_finite(self._finite)
            self._sent += mask
            return
        wire = np.empty((3, self.n_agents, 3))
        finite = np.empty(self.n_agents, dtype=bool)
        if not quantise_full_state(position, velocity, acceleration, wire, finite):
            raise self._non_finite(finite)
        self._sent += mask
        delivered = self.swarm.faults.setpoints_delivered(mask)
        if delivered is not mask:
            self._dropped += mask & ~delivered
        if self.config.faults.latency_s > 0:
            self._uplink.put(self.swarm.t, (delivered, *wire))
        else:
            self.swarm.send_full_state_all(delivered, *wire)

    def flying(self) -> np.ndarray:
        """(N,) supervisor 'flying' bit of every drone."""
        return (self.swarm.supervisor_info & BIT_FLYING) != 0

    def advance(self, dt: float) -> float:
        """Run the simulation dt seconds (delivering delayed setpoints on time); paces to the wall clock if realtime."""
        end = self.swarm.t + dt
        while True:
            due = self._uplink.next_due()
            if due is None or due > end + 1e-12:
                break
            self.swarm.step(max(due - self.swarm.t, 0.0))
            for delivered, position, velocity, acceleration in self._uplink.pop_due(self.swarm.t):
                self.swarm.send_full_state_all(delivered, position, velocity, acceleration)
        self._run_until(end)
        if self.realtime:
            if self._wall_start is None:
                self._wall_start = time.monotonic() - self.swarm.t + dt
            lag = self._wall_start + self.swarm.t - time.monotonic()
            if lag > 0:
                time.sleep(lag)
        return self.swarm.t

    def emergency_stop(self, mask: np.ndarray | None = None) -> None:
        """Cut the motors of the drones in mask at once (latches: they need a reboot)."""
        for i in np.flatnonzero(self._mask(mask)):
            self.swarm.emergency_stop(int(i))

    def close(self) -> None:
        """End the simulation's second thread (large swarms); safe to call twice."""
        self.swarm.close()
        self._closed = True
        self._connected = False

    # ----- internals ----------------------------------------------------------------------------

    def _run_until(self, end: float) -> None:
        """Step to `end`, stopping for telemetry rounds (10 ms, when radio faults are on) and variance samples (100 ms)."""
        period = TELEMETRY_PERIOD_S if self._radio_faults else CONVERGENCE_SAMPLE_PERIOD_S
        t = self.swarm.t
        while t < end - 1e-9:
            next_sample = (math.floor(t / period + 1e-9) + 1.0) * period
            self.swarm.step(min(end, next_sample) - t)
            t = self.swarm.t
            self._snapshot(t)

    def _snapshot(self, t: float) -> None:
        """One telemetry round at time t through the radio faults (queued behind the latency), and the variance samples."""
        if self._radio_faults:
            received = self.swarm.link_up & self.swarm.faults.telemetry_received()
            self._downlink.append((t, received, np.array(self.swarm.est_position), np.array(self.swarm.est_velocity)))
        if t >= self._next_variance_sample - 1e-9:
            self._variance_history.append(np.array(self.swarm.kalman_variance))
            del self._variance_history[:-CONVERGENCE_SAMPLES]
            self._next_variance_sample = t + CONVERGENCE_SAMPLE_PERIOD_S

    @staticmethod
    def _non_finite(finite: np.ndarray) -> TransportError:
        return TransportError(f"non-finite reference for drones {np.flatnonzero(~finite).tolist()}; nothing sent")

    def _mask(self, mask: np.ndarray | None) -> np.ndarray:
        if mask is None:
            return self._all
        mask = np.ascontiguousarray(mask, dtype=bool)
        if mask.shape != (self.n_agents,):
            raise TransportError(f"mask of shape {mask.shape} for a swarm of {self.n_agents} drones")
        return mask

    def _require_connected(self) -> None:
        if not self._connected:
            raise TransportError("the simulated swarm is not connected; call connect() first")
