"""A batch of control ticks held as arrays (ticks, agents, ...) and sent to Rerun column-wise in one go.

Logging one Rerun row per entity per tick costs far more than the flocking step itself, so the
visualization copies each tick into preallocated arrays and, every `capacity` ticks, derives
everything it shows (speeds, errors, bodies and their frames, trails, links) for the whole batch
at once and sends one column chunk per entity with `rerun.send_columns`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import rerun as rr

from cfswarm.viz import paths
from cfswarm.tick_record import Event, Tick
from cfswarm.viz.attitude import BodyShape, axes_of_quaternions, known_attitudes, quaternions_of_axes

LINK_RADIUS_M = 0.012  # drawn radius of a neighbour link with a_ij = 1
TRAIL_EVERY_TICKS = 5  # one trail sample every this many ticks
TRAIL_SAMPLES = 50  # points per trail (with 50 Hz ticks: 5 s of history at 10 Hz)
LEVELS = {"info": "INFO", "warning": "WARN", "error": "ERROR"}

Sender = Callable[..., None]  # send(entity, columns, rows=None): one column chunk on the flight-time timeline


@dataclass(frozen=True)
class SceneScales:
    """Per-recording display scales: gradient arrow length per unit gradient (m per field unit / m), gravity."""

    gradient_scale: float | None  # None: draw gradients as unit directions of fixed length
    gradient_length_m: float
    psi_ref: float | None
    sources: np.ndarray | None  # (K, 2) horizontal or (K, 3) spatial source positions
    gravity_mps2: float  # tilts the commanded body frames (firmware_params/crazyflie_2_1.yaml)
    floor_z: float  # height of the drones' shadows: just above the floor's heat map
    body: BodyShape  # the agents' drawn bodies (cfswarm.viz.attitude.BODY_SHAPES)


class TickBatch:
    """Up to `capacity` ticks of N agents, as arrays, plus the events logged meanwhile."""

    def __init__(self, n_agents: int, capacity: int, scales: SceneScales):
        self.n_agents = n_agents
        self.capacity = capacity
        self.scales = scales
        n, k = n_agents, capacity
        # one row per tick: t (K,), vectors (K, N, 3), per-drone scalars (K, N), swarm scalars (K,)
        self.t = np.empty(k)
        self.positions = np.empty((k, n, 3))
        self.velocities = np.empty((k, n, 3))
        self.true_positions = np.empty((k, n, 3))
        self.true_attitudes = np.empty((k, n, 4))  # quaternions xyzw, NaN where unknown
        self.ref_position = np.empty((k, n, 3))
        self.ref_acceleration = np.empty((k, n, 3))
        self.gradient = np.empty((k, n, 3))
        self.true_gradient = np.empty((k, n, 3))
        self.psi = np.empty((k, n))
        self.battery_v = np.empty((k, n))
        self.latency_s = np.empty((k, n))
        self.packet_loss = np.empty((k, n))
        self.lambda2 = np.empty(k)
        self.min_separation = np.empty(k)
        self.has_truth = np.zeros(k, dtype=bool)
        self.has_health = np.zeros(k, dtype=bool)
        self.upper = np.triu_indices(n, 1)  # (P,) pairs i < j of the interaction graph
        self.links: list[tuple[np.ndarray, np.ndarray]] = []  # per tick: pair indices (L,), a_ij (L,)
        self.events: list[Event] = []
        self.ticks_seen = 0  # ticks appended since the recording started, for the trail cadence
        self.trail_history: np.ndarray | None = None  # (TRAIL_SAMPLES, N, 3) newest last
        self.size = 0

    @property
    def full(self) -> bool:
        return self.size == self.capacity

    def append(self, tick: Tick) -> None:
        """Copy one tick into the next row of the batch arrays (no derived quantities yet)."""
        row = self.size
        state, refs = tick.state, tick.references
        self.t[row] = tick.t
        self.positions[row] = state.positions
        self.velocities[row] = state.velocities
        self.has_truth[row] = state.true_positions is not None
        if state.true_positions is not None:
            self.true_positions[row] = state.true_positions
        self.true_attitudes[row] = np.nan if state.true_attitudes is None else state.true_attitudes
        self.ref_position[row] = refs.position
        self.ref_acceleration[row] = refs.acceleration
        self.gradient[row] = tick.gradient
        self.true_gradient[row] = tick.true_gradient
        self.psi[row] = np.nan if state.psi is None else state.psi
        self.lambda2[row] = tick.lambda2
        self.min_separation[row] = tick.min_separation
        health = tick.health
        self.has_health[row] = health is not None
        if health is not None:
            self.battery_v[row] = health.battery_v
            self.latency_s[row] = health.latency_p95_s if health.latency_p95_s.size else np.nan
            self.packet_loss[row] = health.packet_loss if health.packet_loss.size else np.nan
        weights = np.asarray(tick.adjacency)[self.upper]  # (P,)
        linked = np.flatnonzero(weights > 0.0)
        self.links.append((linked, weights[linked]))
        self.size += 1

    def add_event(self, event: Event) -> None:
        """Queue an event for the text log; it is sent with the batch it arrived in."""
        self.events.append(event)

    def flush(self, recording: rr.RecordingStream) -> None:
        """Send the batch to Rerun as one column chunk per entity, then empty it."""
        k, n = self.size, self.n_agents
        if k == 0:
            self._send_events(recording)
            return
        times = self.t[:k]
        per_tick = np.full(k, n)
        positions = self.positions[:k]
        flat = positions.reshape(-1, 3)

        every_tick = [rr.TimeColumn(paths.TIMELINE, duration=times)]  # shared by the entities logged every tick

        def send(entity: str, columns, rows: np.ndarray | None = None) -> None:
            index = every_tick if rows is None else [rr.TimeColumn(paths.TIMELINE, duration=times[rows])]
            rr.send_columns(entity, indexes=index, columns=columns, recording=recording)

        send(paths.DRONE_ESTIMATE, rr.Points3D.columns(positions=flat).partition(per_tick))
        shadows = flat.copy()
        shadows[:, 2] = self.scales.floor_z
        send(paths.DRONE_SHADOW, rr.Points3D.columns(positions=shadows).partition(per_tick))
        send(paths.DRONE_REFERENCE, rr.Points3D.columns(positions=self.ref_position[:k].reshape(-1, 3)).partition(per_tick))
        truth = self.has_truth[:k]
        if truth.any():
            send(
                paths.DRONE_TRUE,
                rr.Points3D.columns(positions=self.true_positions[:k][truth].reshape(-1, 3)).partition(per_tick[truth]),
                truth,
            )
        send(
            paths.DRONE_VELOCITY,
            rr.Arrows3D.columns(origins=flat, vectors=self.velocities[:k].reshape(-1, 3)).partition(per_tick),
        )
        self._send_bodies(send)
        for entity, gradient in ((paths.GRADIENT_ESTIMATED, self.gradient[:k]), (paths.GRADIENT_TRUE, self.true_gradient[:k])):
            send(entity, rr.Arrows3D.columns(origins=flat, vectors=self._gradient_arrows(gradient).reshape(-1, 3)).partition(per_tick))
        self._send_trails(send)
        self._send_links(send)
        self._send_plots(send)
        self._send_events(recording)
        self.links.clear()
        self.size = 0

    def _send_bodies(self, send: Sender) -> None:
        """Each agent's body box and body-frame arrows: at its true pose where the simulator reports one, else
        at its estimate with the attitude its reference acceleration commands (a real Crazyflie)."""
        k = self.size
        attitudes = self.true_attitudes[:k]
        known = known_attitudes(attitudes)  # (K, N)
        commanded = body_axes(self.ref_acceleration[:k], self.scales.gravity_mps2)  # (K, N, 3 axes, 3)
        axes = np.where(known[..., None, None], axes_of_quaternions(attitudes), commanded)
        at_truth = known & self.has_truth[:k, None]
        centres = np.where(at_truth[..., None], self.true_positions[:k], self.positions[:k]).reshape(-1, 3)
        per_tick = np.full(k, self.n_agents)
        send(paths.DRONE_BODY,
             rr.Boxes3D.columns(centers=centres, quaternions=quaternions_of_axes(axes).reshape(-1, 4)).partition(per_tick))
        vectors = (axes * self.scales.body.axis_length_m).reshape(-1, 3)
        send(paths.DRONE_BODY_FRAME,
             rr.Arrows3D.columns(origins=np.repeat(centres, 3, axis=0), vectors=vectors).partition(3 * per_tick))

    def _gradient_arrows(self, gradient: np.ndarray) -> np.ndarray:
        """Gradient vectors (K, N, 3) as drawn arrows: one fixed scale per recording, or unit directions."""
        length = self.scales.gradient_length_m
        if self.scales.gradient_scale is not None:
            return gradient * self.scales.gradient_scale
        norm = np.linalg.norm(gradient, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(norm > 0.0, gradient / norm * length, 0.0)

    def _send_trails(self, send: Sender) -> None:
        """Trails: every TRAIL_EVERY_TICKS ticks, each drone's last TRAIL_SAMPLES sampled positions as a strip."""
        k, n = self.size, self.n_agents
        tick_numbers = self.ticks_seen + np.arange(k)
        sampled = np.flatnonzero(tick_numbers % TRAIL_EVERY_TICKS == 0)
        self.ticks_seen += k
        if sampled.size == 0:
            return
        samples = self.positions[sampled]  # (D, N, 3)
        if self.trail_history is None:  # a trail starts as its first point repeated
            self.trail_history = np.repeat(samples[:1], TRAIL_SAMPLES, axis=0)
        sequence = np.concatenate([self.trail_history, samples], axis=0)  # (H + D, N, 3)
        windows = np.lib.stride_tricks.sliding_window_view(sequence, TRAIL_SAMPLES, axis=0)[1:]  # (D, N, 3, H)
        strips = np.moveaxis(windows, -1, -2).reshape(-1, TRAIL_SAMPLES, 3)  # (D * N, H, 3)
        self.trail_history = sequence[-TRAIL_SAMPLES:].copy()
        send(paths.DRONE_TRAILS, rr.LineStrips3D.columns(strips=strips).partition(np.full(sampled.size, n)), sampled)

    def _send_links(self, send: Sender) -> None:
        """Neighbour links: one segment per pair with a_ij > 0 (5.6), its radius proportional to a_ij."""
        k = self.size
        counts = np.array([pairs.size for pairs, _ in self.links])  # (K,) one entry per tick, not per agent
        pairs = np.concatenate([p for p, _ in self.links])
        weights = np.concatenate([w for _, w in self.links])
        tick_of_link = np.repeat(np.arange(k), counts)
        i, j = self.upper[0][pairs], self.upper[1][pairs]
        segments = np.stack([self.positions[tick_of_link, i], self.positions[tick_of_link, j]], axis=1)  # (L, 2, 3)
        send(
            paths.NEIGHBOUR_LINKS,
            rr.LineStrips3D.columns(strips=segments, radii=LINK_RADIUS_M * weights).partition(counts),
        )

    def _send_plots(self, send: Sender) -> None:
        """Time series: per drone (one series each) and for the swarm (one series)."""
        k, n = self.size, self.n_agents
        per_tick = np.full(k, n)
        positions = self.positions[:k]

        def scalars(values: np.ndarray, counts: np.ndarray) -> rr.ComponentColumnList:
            return rr.Scalars.columns(scalars=values.ravel()).partition(counts)

        send(paths.PLOT_SPEED, scalars(np.linalg.norm(self.velocities[:k], axis=-1), per_tick))
        send(paths.PLOT_TRACKING_ERROR, scalars(np.linalg.norm(positions - self.ref_position[:k], axis=-1), per_tick))
        if self.scales.sources is not None:
            send(paths.PLOT_DISTANCE_TO_SOURCE, scalars(distance_to_sources(positions, self.scales.sources), per_tick))
        if self.scales.psi_ref is not None:
            send(paths.PLOT_PSI_ERROR, scalars(self.psi[:k] - self.scales.psi_ref, per_tick))
        health = self.has_health[:k]
        if health.any():
            for entity, values in (
                (paths.PLOT_BATTERY, self.battery_v),
                (paths.PLOT_LATENCY, self.latency_s),
                (paths.PLOT_PACKET_LOSS, self.packet_loss),
            ):
                send(entity, scalars(values[:k][health], per_tick[health]), health)
        ones = np.ones(k, dtype=int)
        send(paths.PLOT_MIN_SEPARATION, scalars(self.min_separation[:k], ones))
        send(paths.PLOT_LAMBDA2, scalars(self.lambda2[:k], ones))

    def _send_events(self, recording: rr.RecordingStream) -> None:
        """The queued events as text-log rows at their own flight times, with their levels."""
        if not self.events:
            return
        times = np.array([e.t for e in self.events])  # one entry per event, not per agent
        texts = [e.text if e.agent is None else f"cf{e.agent}: {e.text}" for e in self.events]
        levels = [LEVELS.get(e.level, e.level.upper()) for e in self.events]
        rr.send_columns(
            paths.EVENTS,
            indexes=[rr.TimeColumn(paths.TIMELINE, duration=times)],
            columns=rr.TextLog.columns(text=texts, level=levels),
            recording=recording,
        )
        self.events.clear()



def body_axes(acceleration: np.ndarray, gravity_mps2: float) -> np.ndarray:
    """Body-frame axes (..., 3 axes, 3) of drones tracking the reference acceleration (..., 3) at yaw 0.

    A quadrotor points its thrust axis along a + g e_z (differential flatness); with the yaw the
    full-state setpoints command (0), x_b is the world x axis tilted into the plane normal to z_b.
    The ground station receives no attitude, so this is the commanded attitude, not a measured one.
    """
    thrust = acceleration + np.array([0.0, 0.0, gravity_mps2])
    z_body = thrust / np.linalg.norm(thrust, axis=-1, keepdims=True)
    y_body = np.cross(z_body, np.array([1.0, 0.0, 0.0]))
    y_body /= np.linalg.norm(y_body, axis=-1, keepdims=True)
    x_body = np.cross(y_body, z_body)
    return np.stack([x_body, y_body, z_body], axis=-2)


def distance_to_sources(positions: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """Distance (..., N) from each position (..., N, 3) to its nearest source (K, m).

    Sources given in the plane (m = 2) are measured horizontally, as the thesis reports them for
    planar missions; spatial sources (m = 3) in 3-D.
    """
    m = sources.shape[1]
    gaps = positions[..., None, :m] - sources  # (..., N, K, m)
    return np.min(np.linalg.norm(gaps, axis=-1), axis=-1)
