"""Point-mass agents: double integrators tracking full-state references through a PD law, lockstep and seeded.

The cheapest simulated swarm behind the Transport interface: no attitude, no motors, no LPS,
but the same takeoff/land/watchdog behaviour a Crazyflie shows to the ground station, so
missions and the runner are tested fast; the crazyflie model is the faithful one.
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np

from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.transport import Transport, TransportError
from firmware_params import AnchorLayout, load_crazyflie_constants
from sim.agent_modes import FALLING, GROUND, HIGH_LEVEL, LANDING, SETPOINT
from sim.control_stack.planner import Segments
from sim.faults import FaultInjector
from sim.planned_segments import PlannedSegments
from sim.sampled_agents import SampledAgents

PHYSICS_DT = 0.01
KP = 16.0  # PD gains of the tracking law: about 0.6 s settling, well damped (zeta = 1)
KD = 8.0
MAX_ACCEL = 8.0
GRAVITY = 9.81
_FIRMWARE = load_crazyflie_constants()
LEVEL_OUT_S = _FIRMWARE.commander_wdt_level_out_s  # the firmware's commander watchdog (crazyflie-facts D.8),
SHUTDOWN_S = _FIRMWARE.commander_wdt_shutdown_s  # from the same constants as the Crazyflie model's supervisor
BATTERY_FULL_V = 4.15
BATTERY_DRAIN_V_PER_S = 0.0015

FAULT_STREAM = 1  # the packet-loss draws have their own random stream: a loss-free flight is unchanged by them


class PointMassTransport(Transport):
    """N point masses with the Crazyflie's modes: on the ground, high-level commander, streamed setpoints."""

    is_simulated = True

    def __init__(self, config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool):
        self.config = config
        self.n_agents = starts.shape[0]
        self.rng = np.random.default_rng(config.seed)
        self.realtime = realtime
        self.t = 0.0
        self.position = starts.astype(float).copy()  # (N, 3)
        self.velocity = np.zeros((self.n_agents, 3))
        self.mode = np.full(self.n_agents, GROUND)
        self.segments = Segments(self.n_agents, self.position)  # the firmware planner's rest-to-rest segments
        self.reference = References.hold(self.position)
        self.last_setpoint = np.zeros(self.n_agents)
        self.link_up = np.ones(self.n_agents, dtype=bool)
        self.powered = np.ones(self.n_agents, dtype=bool)
        self.connected = False
        self._wall_start: float | None = None
        self.faults = FaultInjector(config.faults, self.n_agents, np.random.default_rng([config.seed, FAULT_STREAM]))
        self._heard = (np.zeros(self.n_agents), np.full((self.n_agents, 3), np.nan), np.full((self.n_agents, 3), np.nan))

    def connect(self, timeout_s: float = 10.0) -> None:
        """Connect; the first state arrives with the connection (its TOC and params are never lost)."""
        self.connected = True
        self._heard = (np.full(self.n_agents, self.t), self.position.copy(), self.velocity.copy())

    def configure(self, params: Mapping[str, float], anchors: AnchorLayout | None) -> None:
        if not self.connected:
            raise TransportError("configure() before connect()")

    def estimator_converged(self) -> np.ndarray:
        return self.link_up.copy()

    def health(self) -> LinkHealth:
        battery = np.where(self.powered, BATTERY_FULL_V - BATTERY_DRAIN_V_PER_S * self.t, 0.0)
        loss = np.full(self.n_agents, self.config.faults.telemetry_loss)  # the plan's, not a count: no radio here
        return LinkHealth(battery, self.link_up.copy(), np.zeros(self.n_agents), loss)

    def takeoff(self, height_m: float, duration_s: float) -> None:
        mask = (self.mode == GROUND) & self.link_up & self.powered
        self._plan(mask, height_m, duration_s)
        self.mode[mask] = HIGH_LEVEL

    def land(self, duration_s: float, mask: np.ndarray | None = None) -> None:
        mask = self._mask(mask) & np.isin(self.mode, (HIGH_LEVEL, SETPOINT)) & self.link_up
        self._plan(mask, 0.0, duration_s)
        self.mode[mask] = LANDING

    def _plan(self, mask: np.ndarray, height_m: float, duration_s: float) -> None:
        """Plan the agents in mask straight up or down to height_m from rest, as the firmware's takeoff and land do."""
        start = np.column_stack([self.position, np.zeros(self.n_agents)])  # x, y, z, yaw
        goal = start.copy()
        goal[:, 2] = height_m
        rest = np.zeros_like(start)
        self.segments.plan(mask, self.t, start, rest, rest, goal, duration_s)

    def states(self) -> SwarmState:
        """The agents' measured states; where this round's telemetry is lost, the last one heard and its age."""
        valid = self.link_up & self.powered
        noise = self.config.position_noise_m
        measured = self.position + (self.rng.normal(0.0, noise, self.position.shape) if noise > 0 else 0.0)
        heard_t, heard_position, heard_velocity = self._heard
        fresh = self.faults.telemetry_received() & valid
        heard_t[fresh] = self.t
        heard_position[fresh] = measured[fresh]
        heard_velocity[fresh] = self.velocity[fresh]
        valid &= np.isfinite(heard_position).all(axis=1)
        positions = np.where(valid[:, None], heard_position, np.nan)
        velocities = np.where(valid[:, None], heard_velocity, np.nan)
        return SwarmState(self.t, positions, velocities, valid, true_positions=self.position.copy(),
                          age=np.where(valid, self.t - heard_t, np.inf), true_attitudes=self.true_attitudes())

    def true_attitudes(self) -> np.ndarray:
        """(N, 4) NaN: a point mass has no attitude (the models with one say theirs)."""
        return np.full((self.n_agents, 4), np.nan)

    def send(self, references: References, mask: np.ndarray | None = None) -> None:
        mask = self._mask(mask) & self.link_up & self.powered & (self.mode != GROUND) & (self.mode != FALLING)
        mask = self.faults.setpoints_delivered(mask)  # a lost packet leaves the agent on its last setpoint
        for name in ("position", "velocity", "acceleration"):
            getattr(self.reference, name)[mask] = getattr(references, name)[mask]
        self.mode[mask] = SETPOINT
        self.last_setpoint[mask] = self.t

    def flying(self) -> np.ndarray:
        return np.isin(self.mode, (HIGH_LEVEL, SETPOINT, LANDING)) | (self.mode == FALLING) & (self.position[:, 2] > 0.0)

    def advance(self, dt: float) -> float:
        """Let dt of simulated time pass (paced to the wall clock when realtime)."""
        if self._wall_start is None:
            self._wall_start = time.monotonic() - self.t
        self._run(dt)
        if self.realtime:
            delay = self._wall_start + self.t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        return self.t

    def _run(self, dt: float) -> None:
        """The physics of dt, in steps of at most PHYSICS_DT."""
        steps = max(1, int(round(dt / PHYSICS_DT)))
        for _ in range(steps):
            self._physics_step(dt / steps)

    def emergency_stop(self, mask: np.ndarray | None = None) -> None:
        mask = self._mask(mask) & (self.mode != GROUND)
        self.mode[mask] = FALLING

    def close(self) -> None:
        self.connected = False

    def _mask(self, mask: np.ndarray | None) -> np.ndarray:
        return np.ones(self.n_agents, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)

    def _apply_faults(self) -> None:
        for loss in self.config.faults.drone_lost:
            if self.t >= loss.t:
                self.link_up[loss.agent] = False
                if loss.kind == "power":
                    self.powered[loss.agent] = False
                    if self.mode[loss.agent] != GROUND:
                        self.mode[loss.agent] = FALLING

    def _physics_step(self, dt: float) -> None:
        """Advance every agent by dt: track the reference (setpoint or planner), watchdog, fall, rest."""
        self._apply_faults()
        age = self.t - self.last_setpoint
        streaming = self.mode == SETPOINT
        self.mode[streaming & (age > SHUTDOWN_S)] = FALLING
        planned, planned_vel, planned_acc, finished = self.segments.evaluate(self.t)
        planner = (self.mode == HIGH_LEVEL) | (self.mode == LANDING)
        target = np.where(planner[:, None], planned[:, :3], self.reference.position)
        target_vel = np.where(planner[:, None], planned_vel[:, :3], self.reference.velocity)
        target_acc = np.where(planner[:, None], planned_acc[:, :3], self.reference.acceleration)
        level_out = (self.mode == SETPOINT) & (age > LEVEL_OUT_S)
        target = np.where(level_out[:, None], self.position, target)
        target_vel = np.where(level_out[:, None], 0.0, target_vel)
        target_acc = np.where(level_out[:, None], 0.0, target_acc)
        accel = target_acc + KP * (target - self.position) + KD * (target_vel - self.velocity)
        norm = np.linalg.norm(accel, axis=1, keepdims=True)
        accel *= np.minimum(1.0, MAX_ACCEL / np.maximum(norm, 1e-12))
        falling = self.mode == FALLING
        accel[falling] = [0.0, 0.0, -GRAVITY]
        grounded = self.mode == GROUND
        accel[grounded] = 0.0
        self.velocity += dt * accel
        self.velocity[grounded] = 0.0
        self.position += dt * self.velocity
        on_floor = self.position[:, 2] <= 0.0
        self.position[on_floor, 2] = 0.0
        self.velocity[on_floor & ~planner] = 0.0
        touched_down = (self.mode == LANDING) & finished | falling & on_floor
        self.mode[touched_down] = GROUND
        self.position[touched_down, 2] = 0.0  # on the floor, not the plan's last 1e-14 m above it
        self.velocity[touched_down] = 0.0
        self.t += dt


class SampledAgentTransport(PointMassTransport):
    """Agents whose own sampled controller tracks each streamed setpoint until the next (the unicycles, the AUVs).

    Each agent's streaming period is noted, so its controller follows the flocking filter's own
    segment q - (T - age) p between setpoints instead of holding q. A subclass sets `control_dt` (s), its
    compiled `_samples(t, count, *records) -> t` and the `_records` it advances in place.
    """

    def __init__(self, config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool):
        super().__init__(config=config, starts=starts, anchors=anchors, realtime=realtime)
        self.stream_period = np.zeros(self.n_agents)  # (N,) s between the last two streamed setpoints

    def send(self, references: References, mask: np.ndarray | None = None) -> None:
        """Take streamed references as the point masses do, and note each agent's streaming period."""
        previous, streaming = self.last_setpoint.copy(), self.mode == SETPOINT
        super().send(references, mask)
        renewed = self.last_setpoint != previous
        self.stream_period[renewed] = np.where(
            streaming[renewed], np.minimum(self.last_setpoint[renewed] - previous[renewed], LEVEL_OUT_S), 0.0
        )

    def _agent_records(self) -> tuple[SampledAgents, PlannedSegments]:
        """The records every sampled-agent kernel takes over this swarm's arrays (updated in place): the agents' modes,
        setpoints and reported states, and the planner's current segments."""
        agents = SampledAgents(self.mode, self.last_setpoint, self.stream_period, self.reference.position,
                               self.reference.velocity, self.reference.acceleration, self.position, self.velocity)
        return agents, PlannedSegments(self.segments.coefficients, self.segments.t0, self.segments.duration)

    def _run(self, dt: float) -> None:
        """dt in steps of the controller's sample time (the controllers are discretised at it).

        With no drone to lose, all the samples of dt run in one compiled call; else one a call, so a
        drone lost between two samples is lost at the first sample at or after its time.
        """
        steps = max(1, int(round(dt / self.control_dt)))
        batch = 1 if self.config.faults.drone_lost else steps
        for _ in range(steps // batch):
            self._apply_faults()
            self.t = self._samples(self.t, batch, *self._records)
