"""Did the mission meet its goal? Success criteria per mission kind, judged on what the drones truly did.

A flight that completed safely can still miss its goal (a flock stalled 1 m from the source, a
triangle straddling the level curve). The verdict measures each criterion over the last
`window_s` of the flocking phase, on the true positions when the record has them (simulation)
and on the measured estimates otherwise, and compares it with its bound. The runner and replay
compute it from the same record columns, so `cfswarm fly` and `cfswarm replay` print one verdict.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from cfswarm.fields import ScalarField
from cfswarm.navigation import LEVEL_MONITORING, LEVEL_TRACKING, SOURCE_SEEKING

SPEED_INTERVAL_S = 2.0  # speeds are displacements over 2 s: a hovering Crazyflie's LPS jitter is not motion
CONNECTED_LAMBDA2 = 1e-9
GEOFENCE_EVENT = "geofence:"  # how the safety supervisor's geofence interventions begin in the event log


@dataclass(frozen=True)
class SuccessCriteria:
    """Bounds of [mission.success]; None leaves a criterion out. Defaults come from `default_criteria`."""

    window_s: float
    distance_min_m: float | None = None  # each agent's mean distance to its source (source seeking)
    distance_max_m: float | None = None
    centroid_m: float | None = None  # each group's centroid to its source
    sources: int | None = None  # sources that must each have a group at them
    speed_mps: float | None = None  # each agent's mean speed, at rest
    level_error: float | None = None  # each agent's mean |Psi - Psi_ref| (level missions)
    spread_m: float | None = None  # the closest pair's mean distance, at least (level tracking: spread over the set)
    centroid_level_error: float | None = None  # |Psi(centroid) - Psi_ref|
    curve_speed_mps: float | None = None  # alpha, the required speed along the curve (monitoring)
    curve_speed_tolerance_mps: float | None = None
    connected_fraction: float | None = None  # of the flocking ticks with lambda_2 > 0
    geofence_interventions: int | None = None  # most geofence onsets allowed while flocking
    separation_m: float | None = None  # least true separation while flocking


CRITERIA_KEYS = tuple(name for name in SuccessCriteria.__dataclass_fields__)


def lattice_radius(n_agents: int, d: float) -> float:
    """Radius of n discs of diameter d packed hexagonally (density 0.9069): how far a settled lattice reaches."""
    return 0.5 * d * math.sqrt(n_agents / 0.9069)


def default_criteria(kind: str, n_agents: int, d: float, n_sources: int, psi_ref: float | None, speed: float,
                     separation_m: float) -> SuccessCriteria:
    """The criteria a mission gets without [mission.success], derived from the spacing d, the field and the flock.

    Source seeking: each agent within the lattice's radius of a source, every group's centroid
    within d/4 of it, all at rest (5 cm/s) over the last 10 s. Level missions: each agent's mean
    |Psi - Psi_ref| within a quarter of |Psi_ref| (or 0.25) over the last 30 s; tracking also at
    rest with its closest pair at least 3/4 d apart (see _spread), monitoring also at alpha +- 25 %
    along the curve, connected 95 % of the time and never held by the geofence.
    """
    if kind == SOURCE_SEEKING:
        return SuccessCriteria(window_s=10.0, distance_max_m=lattice_radius(n_agents, d) + 0.25 * d,
                               centroid_m=0.25 * d, sources=max(1, min(n_sources, n_agents // 3)), speed_mps=0.05,
                               separation_m=separation_m)
    level = 0.25 * abs(psi_ref) if psi_ref else 0.25
    if kind == LEVEL_TRACKING:
        return SuccessCriteria(window_s=30.0, level_error=level, spread_m=0.75 * d, speed_mps=0.05,
                               separation_m=separation_m)
    return SuccessCriteria(window_s=30.0, level_error=level, curve_speed_mps=speed,
                           curve_speed_tolerance_mps=0.25 * speed, connected_fraction=0.95, geofence_interventions=0,
                           separation_m=separation_m)


@dataclass(frozen=True)
class Criterion:
    """One criterion's measured value against its bounds."""

    name: str
    value: float
    low: float | None
    high: float | None

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        return (self.low is None or self.value >= self.low) and (self.high is None or self.value <= self.high)

    def describe(self) -> str:
        if self.low is not None and self.high is not None:
            bound = f"in [{self.low:.3g}, {self.high:.3g}]"
        elif self.low is not None:
            bound = f">= {self.low:.3g}"
        else:
            bound = f"<= {self.high:.3g}"
        return f"{self.name} {self.value:.3g} {bound} {'ok' if self.passed else 'MISSED'}"


@dataclass(frozen=True)
class Verdict:
    """Every criterion of a flight; met only when the flight completed and each criterion passed."""

    criteria: tuple[Criterion, ...]
    completed: bool
    note: str = ""

    @property
    def met(self) -> bool:
        """Completed and judged: a flight with nothing to judge (no flocking phase) has met nothing."""
        return self.completed and bool(self.criteria) and all(criterion.passed for criterion in self.criteria)

    def line(self) -> str:
        """`verdict: MET|MISSED|NOT MET (...)`, then each criterion with its value and bound."""
        if not self.completed:
            head = "verdict: NOT MET (the flight did not complete)"
        else:
            head = "verdict: MET" if self.met else "verdict: MISSED"
        if self.note:
            head += f" ({self.note})"
        return head + ("; " + "; ".join(c.describe() for c in self.criteria) if self.criteria else "")

    def to_json(self) -> str:
        return json.dumps({"completed": self.completed, "note": self.note, "met": self.met,
                           "criteria": [asdict(c) for c in self.criteria]}, sort_keys=True)

    def values(self) -> dict[str, float]:
        """Criterion name -> measured value, for tables of many flights."""
        return {criterion.name: criterion.value for criterion in self.criteria}


@dataclass(frozen=True)
class FlightTrace:
    """The flocking phase as the verdict needs it: times (T,), positions (T, N, m), psi truth, lambda_2, events."""

    t: np.ndarray
    positions: np.ndarray
    lambda2: np.ndarray
    geofence_onsets: int
    flying: np.ndarray  # (T, N) the agent is in the flock (not lost)


def flight_trace(t: np.ndarray, true: np.ndarray, measured: np.ndarray, valid: np.ndarray, lambda2: np.ndarray,
                 events: list[str]) -> FlightTrace:
    """The flock ticks (T,) as the verdict judges them: true positions (T, N, m) when the whole flight has them
    (simulation), else the estimates; the geofence onsets counted in the ticks' event texts."""
    positions = true if np.isfinite(true).all() else measured
    flying = valid.astype(bool) & np.isfinite(positions).all(axis=-1)
    onsets = sum(text.count(GEOFENCE_EVENT) for text in events if text)
    return FlightTrace(t.astype(float), positions.astype(float), lambda2.astype(float), onsets, flying)


def trace_from_columns(columns: dict[str, np.ndarray], dimension: int) -> FlightTrace | None:
    """The flock ticks of a record's (T, N) column arrays, or None when it has none."""
    flock = columns["phase"][:, 0] == "flock"
    if not flock.any():
        return None
    axes = ("x", "y", "z")[:dimension]
    true = np.stack([columns[f"true_{a}"][flock] for a in axes], axis=-1)
    measured = np.stack([columns[a][flock] for a in axes], axis=-1)
    return flight_trace(columns["t"][flock, 0], true, measured, columns["valid"][flock], columns["lambda2"][flock, 0],
                        columns["event"][flock].ravel().tolist())


def judge(trace: FlightTrace | None, criteria: SuccessCriteria, kind: str, field: ScalarField, psi_ref: float | None,
          height: float, completed: bool) -> Verdict:
    """Measure every criterion that has a bound over the last window_s of the flock and compare."""
    if trace is None or trace.t.size < 2:
        return Verdict((), completed, "no flocking phase to judge")
    window = trace.t >= trace.t[-1] - criteria.window_s
    positions = trace.positions[window]  # (W, N, m)
    flying = trace.flying[window].all(axis=0)  # agents in the flock for the whole window
    if not flying.any():
        return Verdict((), completed, "no agent flew the whole window")
    positions = positions[:, flying]
    out: list[Criterion] = []
    speeds = _interval_velocities(trace.t[window], positions)  # (K, N', m)
    if criteria.speed_mps is not None:
        speed = float(np.linalg.norm(speeds, axis=-1).mean(axis=0).max()) if speeds.size else math.nan
        out.append(Criterion("speed_mps", speed, None, criteria.speed_mps))
    if kind == SOURCE_SEEKING:
        out.extend(_source_criteria(positions, criteria, field))
    else:
        out.extend(_level_criteria(positions, speeds, criteria, field, psi_ref, height))
    if criteria.connected_fraction is not None:
        connected = float(np.mean(trace.lambda2 > CONNECTED_LAMBDA2))
        out.append(Criterion("connected_fraction", connected, criteria.connected_fraction, None))
    if criteria.geofence_interventions is not None:
        out.append(Criterion("geofence_interventions", float(trace.geofence_onsets), None,
                             float(criteria.geofence_interventions)))
    if criteria.separation_m is not None:
        out.append(Criterion("separation_m", _least_separation(trace), criteria.separation_m, None))
    return Verdict(tuple(out), completed)


def _interval_velocities(t: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Displacements over SPEED_INTERVAL_S, divided by it: (K, N, m)."""
    step = max(1, int(round(SPEED_INTERVAL_S / max(float(np.median(np.diff(t))), 1e-9)))) if t.size > 1 else 1
    if positions.shape[0] <= step:
        return np.zeros((0,) + positions.shape[1:])
    elapsed = (t[step:] - t[:-step])[:, None, None]
    return (positions[step:] - positions[:-step]) / elapsed


def _source_criteria(positions: np.ndarray, criteria: SuccessCriteria, field: ScalarField) -> list[Criterion]:
    """Each agent's mean distance to its nearest source; each occupied source's group centroid; sources occupied."""
    m = positions.shape[-1]
    sources = field.sources()[:, :m]  # (K, m)
    mean = positions.mean(axis=0)  # (N, m)
    gaps = np.linalg.norm(mean[:, None, :] - sources[None], axis=-1)  # (N, K)
    nearest = gaps.argmin(axis=1)
    distance = np.linalg.norm(positions[:, :, None, :] - sources[None, None], axis=-1).min(axis=-1).mean(axis=0)  # (N,)
    out: list[Criterion] = []
    if criteria.distance_min_m is not None:
        out.append(Criterion("distance_min_m", float(distance.min()), criteria.distance_min_m, None))
    if criteria.distance_max_m is not None:
        out.append(Criterion("distance_max_m", float(distance.max()), None, criteria.distance_max_m))
    occupied = np.unique(nearest)
    if criteria.centroid_m is not None:
        worst = max(float(np.linalg.norm(mean[nearest == k].mean(axis=0) - sources[k])) for k in occupied)
        out.append(Criterion("centroid_m", worst, None, criteria.centroid_m))
    if criteria.sources is not None:
        out.append(Criterion("sources", float(occupied.size), float(criteria.sources), None))
    return out


def _level_criteria(positions: np.ndarray, speeds: np.ndarray, criteria: SuccessCriteria, field: ScalarField,
                    psi_ref: float | None, height: float) -> list[Criterion]:
    """Each agent's mean |Psi - Psi_ref| (true field), the centroid's, and the speed along the curve."""
    w, n, m = positions.shape
    points = _lift(positions.reshape(-1, m), height)
    error = np.abs(field.value(points) - psi_ref).reshape(w, n).mean(axis=0)
    out: list[Criterion] = []
    if criteria.level_error is not None:
        out.append(Criterion("level_error", float(error.max()), None, criteria.level_error))
    if criteria.spread_m is not None:
        out.append(Criterion("spread_m", _spread(positions), criteria.spread_m, None))
    if criteria.centroid_level_error is not None:
        centroid = _lift(positions.mean(axis=1), height)
        out.append(Criterion("centroid_level_error", float(np.abs(field.value(centroid) - psi_ref).mean()), None,
                             criteria.centroid_level_error))
    if criteria.curve_speed_mps is not None and criteria.curve_speed_tolerance_mps is not None:
        along = math.nan
        if speeds.shape[0]:
            k = speeds.shape[0]
            gradient = field.sign * field.gradient(points)[:, :2].reshape(w, n, 2)[:k]  # of the signed field
            norm = np.maximum(np.linalg.norm(gradient, axis=-1, keepdims=True), 1e-12)
            tangent = np.stack([-gradient[..., 1], gradient[..., 0]], axis=-1) / norm  # R g / |g|, counter-clockwise
            per_agent = np.sum(speeds[..., :2] * tangent, axis=-1).mean(axis=0)  # (N,)
            along = float(per_agent[np.argmax(np.abs(per_agent - criteria.curve_speed_mps))])
        tolerance = criteria.curve_speed_tolerance_mps
        out.append(Criterion("curve_speed_mps", along, criteria.curve_speed_mps - tolerance,
                             criteria.curve_speed_mps + tolerance))
    return out


def _spread(positions: np.ndarray) -> float:
    """The closest pair's distance, each pair's averaged over the window (W, N, m): how far the agents spread.

    Agents on a level set with every pair at least s apart cannot bunch: on a closed curve of
    length L their n gaps sum to L, so none exceeds L - (n - 1) s, and as s nears the largest
    spacing n agents can keep on the set (1.0 m for 5 on the ellipse Psi = 1 of the flight field)
    every gap nears L / n. With a pair field purely repulsive up to d = r, as the thesis's Mission
    II distributes its agents, they push apart until no pair is closer than d or the level pull
    holds them: a bound near d says they spread over the set, not only that they reached it. On a
    surface it says less: six agents 60 degrees apart on a sphere fit round one hemisphere.
    """
    n = positions.shape[1]
    if n < 2:
        return math.inf
    i, j = np.triu_indices(n, 1)
    return float(np.linalg.norm(positions[:, i] - positions[:, j], axis=-1).mean(axis=0).min())


def _lift(points: np.ndarray, height: float) -> np.ndarray:
    return points if points.shape[1] == 3 else np.column_stack([points, np.full(points.shape[0], height)])


def _least_separation(trace: FlightTrace) -> float:
    """The least distance between two flying agents over the whole flocking phase."""
    positions = np.where(trace.flying[..., None], trace.positions, np.nan)
    n = positions.shape[1]
    if n < 2:
        return math.inf
    i, j = np.triu_indices(n, 1)
    gaps = np.linalg.norm(positions[:, i] - positions[:, j], axis=-1)
    return float(np.nanmin(gaps)) if np.isfinite(gaps).any() else math.inf
