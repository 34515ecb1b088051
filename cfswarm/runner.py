"""The mission runner: connect -> configure -> preflight -> takeoff -> flock -> land -> done.

Whatever happens after takeoff (an exception, a failed check, a lost link, Ctrl-C) every drone
still flying is landed; a second Ctrl-C, or a landing that itself fails, emergency-stops. Every
tick is recorded, with the phase, and shown to the visualization when one is attached.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Protocol, TextIO

import numpy as np

from cfswarm.control_loop import ControlLoop, field_sensor_rng, sense_field
from cfswarm.graph import adjacency_matrix, algebraic_connectivity, min_separation
from cfswarm.landing_order import landing_spots, landing_waves
from cfswarm.landing_signals import interrupt_reason
from cfswarm.mission import Mission
from cfswarm.navigation import SOURCE_SEEKING
from cfswarm.record import Recorder
from cfswarm.safety import SafetyAbort
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.takeoff import TakeoffCheck
from cfswarm.tick_record import Event, Tick
from cfswarm.transport import Transport
from cfswarm.verdict import Verdict, flight_trace, judge

PHASES = ("connect", "configure", "preflight", "takeoff", "flock", "land", "done")
CONVERGENCE_TIMEOUT_S = 15.0
SLOW_WARM_UP_S = 3.0
LAND_MARGIN_S = 4.0
SPOT_TOLERANCE_M = 0.1  # a wave lands once each of its drones is this close over its spot: two spots 0.5 m apart keep 0.3
PROGRESS_EVERY_S = 5.0


class TickSink(Protocol):
    """Anything that consumes ticks: the recorder, the visualization."""

    def log_tick(self, tick: Tick) -> None: ...

    def log_event(self, event: Event) -> None: ...


@dataclass
class FlightResult:
    """The outcome of one flight, for the summary and for tests."""

    mission: Mission
    completed: bool
    abort_reason: str | None
    final_positions: np.ndarray  # (N, 3) measured at the end of the flock phase
    final_true_positions: np.ndarray | None
    final_speed: np.ndarray  # (N,)
    final_psi: np.ndarray  # (N,)
    min_separation_m: float
    min_true_separation_m: float
    final_lambda2: float
    flock_time_s: float
    landed: np.ndarray
    events: list[Event] = field(default_factory=list)
    record_path: str | None = None
    verdict: Verdict | None = None

    def distance_to_source(self) -> np.ndarray:
        """Horizontal (2-D) or full distance of each drone to the nearest source of the field."""
        m = self.mission.dimension
        sources = self.mission.field.sources()
        m_src = min(m, sources.shape[1])
        diff = self.final_positions[:, None, :m_src] - sources[None, :, :m_src]
        return np.linalg.norm(diff, axis=-1).min(axis=1)


class MissionRunner:
    """Flies one mission on one transport, recording every tick."""

    def __init__(self, mission: Mission, transport: Transport, recorder: Recorder | None = None,
                 viz: TickSink | None = None, out: TextIO | None = sys.stderr, connect_timeout_s: float = 10.0):
        self.mission = mission
        self.transport = transport
        self.recorder = recorder
        self.viz = viz
        self.out = out
        self.connect_timeout_s = connect_timeout_s
        self.loop = ControlLoop(mission)
        self.rng = field_sensor_rng(mission.sim.seed)
        self.dt = 1.0 / mission.rate_hz
        self.phase = "connect"
        self.events: list[Event] = []
        self.pending_events: list[Event] = []
        self.min_sep = np.inf
        self.min_true_sep = np.inf
        self.last_lambda2 = 0.0
        self.flock_state: SwarmState | None = None
        self.flock_time = 0.0
        self.trace: list[tuple] = []  # (t, true, measured, valid, lambda2, events) a flock tick, one append: a Ctrl-C cannot split it
        self.airborne = False
        self.floor_z = np.zeros(mission.n_agents)  # each drone's estimated z on the floor, at preflight
        self._t = 0.0
        n = mission.n_agents
        self.hold = References.hold(np.column_stack([mission.starts[:, :2], np.full(n, mission.takeoff_height_m)]))

    def run(self) -> FlightResult:
        """Fly the mission to the end, or land on the first failure; never leaves a drone in the air."""
        abort: str | None = None
        completed = False
        try:
            self._connect_and_configure()
            self._preflight()
            self._takeoff()
            self._flock()
            completed = True
        except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM raised as cfswarm.landing_signals.Terminated
            abort = interrupt_reason(exc)
        except SafetyAbort as exc:
            abort = str(exc)
        except Exception as exc:  # any failure of a backend or of the code lands the swarm, then is reported
            abort = f"{type(exc).__name__}: {exc}"
        if abort is not None:
            self._event("error", f"abort: {abort}")
        landed = self._land_everything()
        self._set_phase("done")
        self._record_tick(self._safe_state(), self.hold, None)
        verdict = self._judge(completed and abort is None)
        if self.recorder is not None:
            self.recorder.annotate({"verdict": verdict.to_json()})
        return self._result(completed and abort is None, abort, landed, verdict)

    def _judge(self, completed: bool) -> Verdict:
        """The mission's success criteria over the flocking phase this runner saw (see cfswarm.verdict)."""
        m = self.mission
        trace = None
        if self.trace:
            t, true, measured, valid, lambda2, events = zip(*self.trace)
            trace = flight_trace(np.array(t), np.array(true), np.array(measured), np.array(valid), np.array(lambda2),
                                 list(events))
        return judge(trace, m.success, m.kind, m.field, m.psi_ref, m.takeoff_height_m, completed)

    def _say(self, text: str) -> None:
        if self.out is not None:
            print(text, file=self.out, flush=True)

    def _event(self, level: str, text: str, agent: int | None = None, said: bool = False) -> None:
        """Record (and show in the viewer) an event; warnings, errors, phases and `said` info are also printed."""
        event = Event(self.transport_time(), level, text, agent)
        self.events.append(event)
        self.pending_events.append(event)
        if self.viz is not None:
            self.viz.log_event(event)
        if said or level != "info" or text.startswith("phase"):
            self._say(f"[{event.t:7.2f} s] {level}: {text}")

    def transport_time(self) -> float:
        """Flight time of the latest measured state."""
        return self._t

    def _set_phase(self, phase: str) -> None:
        self.phase = phase
        self._event("info", f"phase {phase}")

    def _safe_state(self) -> SwarmState:
        try:
            return self._measure()
        except Exception:  # the link may be gone at the very end; the record still closes cleanly
            n = self.mission.n_agents
            nan = np.full((n, 3), np.nan)
            return SwarmState(self.transport_time(), nan, nan, np.zeros(n, dtype=bool), np.full(n, np.nan))

    def _measure(self) -> SwarmState:
        """The transport's state with psi measured at each drone by the ground station's field sensor."""
        state = self.transport.states()
        self._t = state.t
        return state.with_psi(sense_field(self.mission.field, state, self.rng))

    def _connect_and_configure(self) -> None:
        self._set_phase("connect")
        self.transport.connect(self.connect_timeout_s)
        self._record_tick(self._measure(), self.hold, None)
        self._set_phase("configure")
        self.transport.configure(self.mission.params, self.mission.anchors)
        self._record_tick(self._measure(), self.hold, None)

    def _preflight(self) -> None:
        self._set_phase("preflight")
        # First the flocking tick's machine code (a first flight on a fresh install compiles it, a minute on a
        # busy laptop), then the checks: they judge the swarm as it stands at takeoff, on a fresh clock.
        started = time.monotonic()
        self.loop.warm_up(self.transport.states())
        if time.monotonic() - started > SLOW_WARM_UP_S:  # said, not recorded: a record holds no wall time
            self._say(f"the flocking tick took {time.monotonic() - started:.0f} s to compile (once per install and "
                      "version); the drones waited on the floor")
        waited = 0.0
        while True:  # a log packet late on a busy radio makes one snapshot stale: wait for a whole, fresh swarm
            converged = self.transport.estimator_converged()
            if (converged.all() and self.transport.states().valid.all()) or waited >= CONVERGENCE_TIMEOUT_S:
                break
            self.transport.advance(0.1)
            waited += 0.1
        state = self._measure()
        health = self.transport.health()
        self._record_tick(state, self.hold, health)
        problems = self.loop.safety.preflight(state, health, converged)
        if problems:
            raise SafetyAbort("preflight failed: " + "; ".join(problems))
        self.floor_z = state.positions[:, 2].copy()

    def _takeoff(self) -> None:
        self._set_phase("takeoff")
        m = self.mission
        self.transport.takeoff(m.takeoff_height_m, m.takeoff_duration_s)
        self.airborne = True
        height = TakeoffCheck(m, self.floor_z, self.transport_time())
        end = self.transport_time() + m.takeoff_hold_s
        while self.transport_time() < end - 1e-9:
            self.transport.advance(self.dt)
            state = self._measure()
            health = self.transport.health()
            self._check_takeoff(state, health, height)
            self._record_tick(state, self.hold, health)
        if not height.judged:
            self._abort_takeoff(height.judge(self.transport_time(), self.loop.safety.usable))

    def _check_takeoff(self, state: SwarmState, health: LinkHealth, height: TakeoffCheck) -> None:
        """The in-flight checks (drones lost, arena, spacing, battery) while the high-level commander climbs, and
        at the takeoff deadline whether every drone still flying got to the takeoff height (cfswarm.takeoff)."""
        safety = self.loop.safety
        events, abort = safety.hazards(state.t, state, health, safety.active_mask(state, health))
        for event in events:
            self._event(event.level, f"{event.text} (during takeoff)", event.agent)
        self._abort_takeoff(abort)
        self._abort_takeoff(height.observe(state.t, state.positions[:, 2], safety.usable))

    def _abort_takeoff(self, reason: str | None) -> None:
        if reason is not None:
            raise SafetyAbort(f"{reason} (during takeoff)")

    def _flock(self) -> None:
        self._set_phase("flock")
        m = self.mission
        state = self._measure()
        self.loop.start(state)
        start = state.t
        next_progress = start + PROGRESS_EVERY_S
        steps = int(round(m.duration_s * m.rate_hz))
        for _ in range(steps):
            health = self.transport.health()
            step = self.loop.step(state, health)
            if step.switched:
                self._event("info", self.loop.switch.switch.describe(), said=True)
            verdict = step.verdict
            for event in verdict.events:
                self._event(event.level, event.text, event.agent)
            if verdict.abort is not None:
                raise SafetyAbort(verdict.abort)
            self.transport.send(verdict.references, verdict.active)
            self.flock_state = state
            self._record_tick(state, verdict.references, health, step.output.gradient, step.output.pairs,
                              step.output.adjacency, verdict.active)
            self.transport.advance(self.dt)
            state = self._measure()
            self.flock_time = state.t - start
            if state.t >= next_progress:
                next_progress += PROGRESS_EVERY_S
                self._say(self._progress_line(state))
        self.flock_state = state

    def _progress_line(self, state: SwarmState) -> str:
        m = self.mission
        text = f"[{state.t:7.2f} s] flock {self.flock_time:5.1f}/{m.duration_s:.0f} s"
        if m.kind == SOURCE_SEEKING:
            sources = m.field.sources()
            k = min(m.dimension, sources.shape[1])
            dist = np.linalg.norm(state.positions[:, None, :k] - sources[None, :, :k], axis=-1).min(axis=1)
            text += f", distance to source {np.array2string(dist, precision=2)} m"
        else:
            text += f", |psi - psi_ref| {np.array2string(np.abs(state.psi - m.psi_ref), precision=2)}"
        return text + f", lambda2 {self.last_lambda2:.2f}"

    def _land_everything(self) -> np.ndarray:
        """Land every drone still flying; emergency-stop if landing fails or the pilot presses Ctrl-C again."""
        n = self.mission.n_agents
        if not self.airborne:
            return np.ones(n, dtype=bool)
        self._set_phase("land")
        try:
            positions, waves = self._landing_waves()
            staged = len(waves) > 1  # a planar flock lands at once, each drone under itself
            if staged:
                order = "; then ".join(str(np.flatnonzero(wave).tolist()) for wave in waves)
                self._event("info", f"landing in {len(waves)} waves, the lowest first (drones above others): {order}",
                            said=True)
            margin = self.mission.safety.geofence_margin_m
            spots = landing_spots(positions, waves, self.mission.arena_min[:2] + margin,
                                  self.mission.arena_max[:2] - margin)
            hover = References.hold(np.nan_to_num(np.column_stack([spots, positions[:, 2]])))  # a later wave's: at its spot
            waiting = np.logical_or.reduce(waves)
            for wave in waves:
                if staged:
                    self._await_spots(wave, hover, waiting)
                self.transport.land(self.mission.land_duration_s, wave if staged else None)
                waiting &= ~wave
                self._await_touchdown(wave, hover, waiting)
            still = self.transport.flying()
            if still.any():
                self._event("error", f"drones {np.flatnonzero(still).tolist()} did not land in time: emergency stop")
                self.transport.emergency_stop(still)
            return ~still
        except KeyboardInterrupt:
            self._event("error", "second Ctrl-C: emergency stop of every drone")
            self.transport.emergency_stop()
            return np.zeros(n, dtype=bool)
        except Exception as exc:  # a failed landing must still cut the motors
            self._event("error", f"landing failed ({type(exc).__name__}: {exc}): emergency stop")
            self.transport.emergency_stop()
            return np.zeros(n, dtype=bool)

    def _landing_waves(self) -> tuple[np.ndarray, list[np.ndarray]]:
        """The drones' estimated positions (N, 3) as the landing begins and the waves they land in
        (cfswarm.landing_order); all in one wave when the states cannot be read. Read without the field
        sensor, whose random draws belong to the ticks it measures."""
        flying = self.transport.flying()
        try:
            positions = self.transport.states().positions
        except Exception:  # the link may be gone at the very end: land what flies, at once
            return np.full((flying.shape[0], 3), np.nan), [flying]
        return positions, landing_waves(positions, flying)

    def _await_spots(self, wave: np.ndarray, hover: References, waiting: np.ndarray) -> None:
        """Hover the waiting drones until those of `wave` are within SPOT_TOLERANCE_M of their spots (an AUV turns
        before it moves sideways, so it may still be on its way), or for as long as the farthest needs at the speed
        cap plus land_duration_s + LAND_MARGIN_S; then it lands where it is, with a warning."""
        spots = hover.position[:, :2]
        limit = self.mission.safety.max_speed_mps
        deadline = None
        try:
            state = self.transport.states()  # without the field sensor, whose draws belong to the ticks it measures
        except Exception:  # the link may be gone: land what flies
            return
        while True:
            off = np.hypot(*(state.positions[:, :2] - spots).T)
            late = wave & state.valid & (off > SPOT_TOLERANCE_M)
            if not late.any():
                return
            if deadline is None:
                deadline = self.transport_time() + off[late].max() / limit + self.mission.land_duration_s + LAND_MARGIN_S
            elif self.transport_time() >= deadline:
                self._event("warning", f"drones {np.flatnonzero(late).tolist()} are {off[late].max():.2f} m from their "
                                       "landing spots: landing where they are")
                return
            self.transport.send(hover, waiting)
            self.transport.advance(self.dt)
            state = self._safe_state()  # invalid throughout if the link is gone: then it lands what flies
            self._record_tick(state, self.hold, None)

    def _await_touchdown(self, wave: np.ndarray, hover: References, waiting: np.ndarray) -> None:
        """Fly the land phase until the drones of wave are down (or land_duration_s + LAND_MARGIN_S), the drones
        waiting for a later wave hovering at their own height over the spot they will land on."""
        deadline = self.transport_time() + self.mission.land_duration_s + LAND_MARGIN_S
        while self.transport_time() < deadline:
            if waiting.any():
                self.transport.send(hover, waiting)
            self.transport.advance(self.dt)
            self._record_tick(self._safe_state(), self.hold, None)
            if not (self.transport.flying() & wave).any():
                break

    def _record_tick(self, state: SwarmState, refs: References, health: LinkHealth | None,
                     gradient: np.ndarray | None = None, pairs: np.ndarray | None = None,
                     weights: np.ndarray | None = None, active: np.ndarray | None = None) -> None:
        n = state.n_agents
        valid_pos = state.positions[state.valid]
        sep = min_separation(valid_pos)
        if self.phase == "flock":
            self.min_sep = min(self.min_sep, sep)
        if state.true_positions is not None and self.airborne and self.phase in ("takeoff", "flock", "land"):
            flying = state.true_positions[:, 2] > 0.05
            self.min_true_sep = min(self.min_true_sep, min_separation(state.true_positions[flying]))
        matrix = None
        if pairs is not None and weights is not None and pairs.size:
            matrix = adjacency_matrix(n, pairs, weights)
            flock = np.flatnonzero(active) if active is not None else np.arange(n)
            self.last_lambda2 = algebraic_connectivity(matrix[flock][:, flock])  # the drones still in the flock
        elif pairs is not None:
            self.last_lambda2 = 0.0
        adjacency = None  # only the live view draws the (N, N) graph
        if self.viz is not None and matrix is None:
            adjacency = np.zeros((n, n))
        elif self.viz is not None:
            adjacency = matrix if isinstance(matrix, np.ndarray) else matrix.toarray()
        if self.phase == "flock":
            self._trace(state, self.last_lambda2)
        if self.recorder is None and self.viz is None:  # a campaign's flight: the verdict needs only the trace
            self.pending_events.clear()
            return
        true_gradient = self.mission.field.gradient(np.nan_to_num(state.positions))
        tick = Tick(state.t, self.phase, state, refs, gradient if gradient is not None else np.zeros((n, 3)),
                    true_gradient, adjacency, self.last_lambda2 if self.phase == "flock" else 0.0, sep, health,
                    tuple(self.pending_events))
        self.pending_events.clear()
        if self.recorder is not None:
            self.recorder.append(tick)
        if self.viz is not None:
            self.viz.log_tick(tick)

    def _trace(self, state: SwarmState, lambda2: float) -> None:
        """Keep what the verdict judges of a flock tick (cfswarm.verdict.flight_trace, which replay uses too)."""
        m = self.mission.dimension
        true = state.true_positions[:, :m] if state.true_positions is not None else np.full((state.n_agents, m), np.nan)
        events = "\n".join(event.text for event in self.pending_events)
        self.trace.append((state.t, true.copy(), state.positions[:, :m].copy(), state.valid.copy(), lambda2, events))

    def _result(self, completed: bool, abort: str | None, landed: np.ndarray, verdict: Verdict) -> FlightResult:
        state = self.flock_state or self._safe_state()
        speed = np.linalg.norm(state.velocities[:, : self.mission.dimension], axis=1)
        return FlightResult(
            self.mission, completed, abort, state.positions.copy(),
            None if state.true_positions is None else state.true_positions.copy(), speed,
            state.psi.copy() if state.psi is not None else np.full(state.n_agents, np.nan),
            float(self.min_sep), float(self.min_true_sep), float(self.last_lambda2), float(self.flock_time), landed,
            list(self.events), str(self.recorder.path) if self.recorder is not None else None, verdict,
        )
