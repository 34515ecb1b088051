"""Mission files (TOML): parsed and validated before anything connects.

Every problem is a MissionError naming the file and the key (`flocking.r`, `agents[2].start`);
the CLI turns it into exit code 2 and nothing flies. Built-in missions ship in cfswarm/missions/.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cfswarm.estimation import minimum_neighbours
from cfswarm.fields import GaussianField, QuadraticField, ScalarField, SumField
from cfswarm.flocking import PairPotential
from cfswarm.lattice_switch import LatticeSwitch
from cfswarm.flocking_filter import (ALIGNMENT_MODES, COUPLING_MODES, GRADIENT_MODES, HESSIAN_MODES, NAVIGATION_MODES, OWN_SAMPLES,
                                     FlockingParams)
from cfswarm.navigation import LEVEL_MONITORING, LEVEL_TRACKING, MISSION_KINDS, SOURCE_SEEKING, MissionLaw
from cfswarm.sim_config import DEFAULT_LATENCY_S, DEFAULT_LOSS, DEFAULT_RATE_HZ, PeerRadioConfig
from cfswarm.sim_config import DroneLoss, FaultPlan, SimConfig
from cfswarm.toml_limits import check_toml_text
from cfswarm.verdict import CRITERIA_KEYS, SuccessCriteria, default_criteria
from firmware_params import (DEFAULT_ANCHORS, DEFAULT_FLIGHT_PARAMS, AnchorLayout, ConfigError,
                             check_params_against_anchors, check_params_against_firmware, is_finite, load_anchors,
                             load_crazyflie_constants, load_param_file)
from firmware_params.errors import read_text_file
from firmware_params.param_bounds import check_params_against_bounds

BUILTIN_DIR = Path(__file__).resolve().parent / "missions"
AGENT_MODELS = ("crazyflie", "point_mass", "unicycle", "auv")
URI_SCHEMES = ("radio://", "usb://", "serial://", "udp://", "debug://")
ANCHOR_HULL_TOLERANCE_M = 0.5  # TDoA fixes degrade quickly outside the anchors' hull
DEFAULT_MEMORY_S = 3.0  # with m + 1 agents every agent fits one shared plane; its own readings make the fit local


# The physical range (low, high, unit) of every number a mission file gives, keyed as the error names it
# (list indices dropped); a value outside it is refused at load. Chosen so that a lab flight of
# Crazyflie 2.1s under LPS, and the thesis's simulated ground-robot fields of up to 100 m, fit inside.
PHYSICAL_RANGES: dict[str, tuple[float, float, str]] = {
    # Timing: a flock phase of a tick to an hour at 1-500 Hz (the radio's budget); the high-level
    # commander's climb and descent take seconds, and a takeoff hold longer than 10 min drains a battery.
    "mission.duration_s": (0.02, 3600.0, "s"), "mission.rate_hz": (1.0, 500.0, "Hz"),
    "mission.takeoff_height_m": (0.1, 10.0, "m"), "mission.takeoff_duration_s": (0.1, 60.0, "s"),
    "mission.takeoff_hold_s": (0.1, 600.0, "s"), "mission.land_duration_s": (0.1, 60.0, "s"),
    # The speed along a level curve stays below the Crazyflie's 3 m/s velocity cap (param_bounds.yaml);
    # psi_ref is in the field's units and is narrowed further to the field's span inside the arena.
    "mission.speed": (0.0, 3.0, "m/s"), "mission.psi_ref": (-1e9, 1e9, "field units"),
    # Positions: an arena, a source or a start within 1 km of the origin (beyond that it is millimetres).
    "arena.min": (-1000.0, 1000.0, "m"), "arena.max": (-1000.0, 1000.0, "m"), "agents.start": (-1000.0, 1000.0, "m"),
    "field.center": (-1000.0, 1000.0, "m"), "field.terms.center": (-1000.0, 1000.0, "m"),
    # Field shape: a weight w (1/m^2) sets a width 1/sqrt(w) from 1 cm to 1 km, so the field has a gradient
    # somewhere in the arena; amplitudes, offsets and a sensor's SNR (-30 dB: noise 30x the signal, to
    # 100 dB: a lab instrument) that a float computes without overflow.
    "field.weights": (1e-6, 1e4, "1/m^2"), "field.terms.weights": (1e-6, 1e4, "1/m^2"),
    "field.amplitude": (1e-6, 1e6, "field units"), "field.terms.amplitude": (1e-6, 1e6, "field units"),
    "field.offset": (-1e9, 1e9, "field units"), "field.terms.offset": (-1e9, 1e9, "field units"),
    "field.noise_snr_db": (-30.0, 100.0, "dB"),
    # Flocking: spacings from 0.1 m (two Crazyflies' propellers apart) to 100 m, ranges to the radio's 1 km;
    # the sigma-norm epsilon and the action function's a, b are dimensionless shape constants; the gains
    # (1/s, 1/s^2) stay where a 500 Hz Euler step of the filter is still stable.
    "flocking.d": (0.1, 100.0, "m"), "flocking.r": (0.1, 200.0, "m"), "flocking.comm_range": (0.1, 1000.0, "m"),
    "flocking.epsilon": (1e-3, 1.0, ""), "flocking.a": (1e-3, 1e3, ""),  # the bump's h: (0, 1) where it is read
    "flocking.b": (1e-3, 1e3, ""), "flocking.c": (0.0, 100.0, "1/s"), "flocking.c1": (0.0, 100.0, "1/s^2"),
    "flocking.c2": (0.0, 100.0, "1/s"), "flocking.beta": (0.0, 100.0, "1/s"), "flocking.mu": (1e-9, 1e9, ""),
    "flocking.memory_s": (0.0, 60.0, "s"),
    "flocking.prior_weight": (0.0, 100.0, ""),  # the previous estimate's weight relative to the readings
    # Mission II's switch to another lattice: its spacings as d and r; the level band in the field's units, the
    # time the flock must stay in it within the flight's hour.
    "flocking.switch.d": (0.1, 100.0, "m"), "flocking.switch.r": (0.1, 200.0, "m"),
    "flocking.switch.level_error": (0.0, 1e9, "field units"), "flocking.switch.hold_s": (0.0, 3600.0, "s"),
    # Safety: separations from a propeller's span (0.1 m) to 10 m; speeds and accelerations a Crazyflie
    # can fly (3 m/s, 10 m/s^2 at 40 deg tilt); a state older than the firmware's 2 s commander watchdog
    # means the drone has already cut its motors; battery voltages of a 1S LiPo.
    "safety.min_separation_m": (0.1, 10.0, "m"), "safety.max_speed_mps": (0.01, 3.0, "m/s"),
    "safety.max_accel_mps2": (0.01, 10.0, "m/s^2"), "safety.geofence_margin_m": (0.0, 10.0, "m"),
    "safety.min_battery_v": (2.0, 5.0, "V"), "safety.preflight_battery_v": (2.0, 5.0, "V"),  # narrowed to the cell's
    # shutdown..full voltages by _check_battery_limits
    "safety.stale_timeout_s": (0.01, 2.0, "s"),
    # Success bounds: distances within the arena's reach, speeds a drone can fly, a window inside the flight.
    "mission.success.distance_max_m": (0.0, 1000.0, "m"), "mission.success.distance_min_m": (0.0, 1000.0, "m"),
    "mission.success.centroid_m": (0.0, 1000.0, "m"), "mission.success.speed_mps": (0.0, 3.0, "m/s"),
    "mission.success.separation_m": (0.0, 10.0, "m"), "mission.success.level_error": (0.0, 1e9, "field units"),
    "mission.success.centroid_level_error": (0.0, 1e9, "field units"), "mission.success.spread_m": (0.0, 1000.0, "m"),
    "mission.success.curve_speed_mps": (0.0, 3.0, "m/s"), "mission.success.curve_speed_tolerance_mps": (0.0, 3.0, "m/s"),
    "mission.success.window_s": (0.02, 3600.0, "s"), "mission.success.connected_fraction": (0.0, 1.0, ""),
    "mission.success.sources": (0, 10000, ""), "mission.success.geofence_interventions": (0, 1e6, ""),
    # Simulation: a seed numpy takes; faults as probabilities or seconds within the flight's hour.
    "sim.seed": (0, 2**63 - 1, ""), "sim.position_noise_m": (0.0, 1.0, "m"),
    "sim.faults.setpoint_loss": (0.0, 1.0, ""), "sim.faults.telemetry_loss": (0.0, 1.0, ""),
    "sim.faults.latency_s": (0.0, 1.0, "s"), "sim.faults.lps_outlier_rate": (0.0, 1.0, ""),
    "sim.faults.battery_start_v": (2.5, 4.4, "V"), "sim.faults.drone_lost.agent": (0, 10000, ""),
    "sim.faults.drone_lost.t": (0.0, 5000.0, "s"), "sim.faults.lps_outages": (0.0, 5000.0, "s"),
    "sim.peer_radio.rate_hz": (0.1, 500.0, "Hz"), "sim.peer_radio.latency_s": (0.0, 1.0, "s"),
    "sim.peer_radio.loss": (0.0, 1.0, ""),
}
RELEASE_PATTERN = re.compile(r"20\d\d\.(0[1-9]|1[0-2])(\.\d{1,3})?")  # a firmware release tag: 2026.08, 2025.12.1
START_ON_FLOOR_M = 0.05  # a drone takes off from the floor: its start z within this of 0 (a crate or a mat)


class MissionError(ConfigError):
    """A mission file that cannot fly: names the file, the key and what is wrong."""


@dataclass(frozen=True)
class SafetyLimits:
    """Limits the ground station enforces every tick (geofence, spacing, speed, staleness, battery)."""

    min_separation_m: float = 0.25
    max_speed_mps: float = 0.5
    max_accel_mps2: float = 2.0
    geofence_margin_m: float = 0.1
    min_battery_v: float = 3.3
    stale_timeout_s: float = 0.5
    preflight_battery_v: float = 3.7


@dataclass(frozen=True)
class Mission:
    """A validated mission: everything the runner, the transports and the recorder need."""

    name: str
    source: str
    kind: str
    duration_s: float
    rate_hz: float
    takeoff_height_m: float
    takeoff_duration_s: float
    takeoff_hold_s: float
    land_duration_s: float
    dimension: int
    field: ScalarField
    law: MissionLaw
    flocking: FlockingParams
    arena_min: np.ndarray
    arena_max: np.ndarray
    safety: SafetyLimits
    sim: SimConfig
    starts: np.ndarray  # (N, 3) resting positions on the floor
    uris: tuple[str | None, ...]
    params_file: Path
    anchors_file: Path
    params: dict[str, float]
    anchors: AnchorLayout
    success: SuccessCriteria
    base_dir: Path | None = None
    raw: dict = field(repr=False, default_factory=dict)
    lattice_switch: LatticeSwitch | None = None  # [flocking.switch]: Mission II's switch to another lattice

    @property
    def n_agents(self) -> int:
        return int(self.starts.shape[0])

    @property
    def min_agents(self) -> int:
        """Agents the mission needs in flight: enough neighbours for the estimator, and at least one."""
        if self.flocking.gradient != "estimated":
            return 1
        return minimum_neighbours(self.dimension, False) + 1

    @property
    def psi_ref(self) -> float | None:
        return None if self.kind == SOURCE_SEEKING else self.law.psi_ref * self.field.sign

    def in_force(self) -> dict[str, float | str]:
        """The flocking values this mission flies with, defaults resolved, as numbers (the record keeps them)."""
        f = self.flocking
        pot = f.potential
        return {"navigation": f.navigation, "gradient": f.gradient, "hessian": f.hessian, "comm_range": f.comm_range,
                "d": pot.d, "r": pot.r, "epsilon": pot.epsilon, "h": pot.h, "a": pot.a, "b": pot.b, "c": f.c,
                "c1": f.c1, "c2": f.c2, "mu": self.law.mu, "beta": self.law.beta, "max_speed": f.max_speed,
                "memory_s": f.memory_s, "prior_weight": f.prior_weight, "alignment": f.alignment,
                "coupling": f.coupling,
                **_peer_radio_in_force(self.sim.peer_radio), **_switch_in_force(self.lattice_switch)}

    def with_overrides(self, *, seed: int | None = None, duration_s: float | None = None,
                       agent_model: str | None = None) -> "Mission":
        """The same mission with CLI overrides of the seed, the flocking duration or the agent model (validated)."""
        raw = _deep_copy(self.raw)
        if seed is not None:
            raw.setdefault("sim", {})["seed"] = seed
        if duration_s is not None:
            raw.setdefault("mission", {})["duration_s"] = duration_s
        if agent_model is not None:
            raw.setdefault("sim", {})["agent_model"] = agent_model
        return parse_mission(raw, self.source, self.name, self.base_dir)


def _peer_radio_in_force(radio: PeerRadioConfig | None) -> dict[str, float | str]:
    """How the neighbours' measurements reach each fit: "ground_station", or "peer_radio" with its figures."""
    if radio is None:
        return {"neighbour_data": "ground_station"}
    return {"neighbour_data": "peer_radio", "peer_radio_rate_hz": float(radio.rate_hz),
            "peer_radio_latency_s": float(radio.latency_s), "peer_radio_loss": float(radio.loss)}


def _switch_in_force(switch: LatticeSwitch | None) -> dict[str, float]:
    """Mission II's lattice switch: the spacings it switches to and its condition (none without [flocking.switch])."""
    if switch is None:
        return {}
    return {"switch_d": switch.potential.d, "switch_r": switch.potential.r, "switch_level_error": switch.level_error,
            "switch_hold_s": switch.hold_s}


def _deep_copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep_copy(v) for v in value]
    return value


def builtin_missions() -> list[str]:
    """Names of the flocking missions shipped with cfswarm (cfswarm/missions/; formation-* are cfswarm.formation's)."""
    return sorted(path.stem for path in BUILTIN_DIR.glob("*.toml") if not path.stem.startswith("formation-"))


def load_mission(name_or_path: str | Path) -> Mission:
    """Load a built-in mission by name or a TOML file by path, validated."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists() and (BUILTIN_DIR / f"{path.name}.toml").exists():
        path = BUILTIN_DIR / f"{path.name}.toml"
    if not path.exists():
        raise MissionError(
            name_or_path, None, f"no such mission file or built-in mission (built-in: {', '.join(builtin_missions())})"
        )
    return parse_mission(read_mission_toml(path), str(path), path.stem, path.parent)


def read_mission_toml(path: Path) -> dict:
    """A mission file's TOML table, read within the size and nesting limits; a syntax error names its line."""
    text = read_text_file(path, "mission file", error=MissionError)
    check_toml_text(text, path, error=MissionError)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        hint = " (a key or table given twice?)" if "overwrite" in str(exc) else ""
        raise MissionError(path, _toml_error_line(exc, text), f"not valid TOML: {exc}{hint}; fix the syntax on that line") from None


def _toml_error_line(exc: tomllib.TOMLDecodeError, text: str) -> str:
    """`line N` where the TOML syntax error is (its message says so; at the end of the document, the last line)."""
    found = re.search(r"at line (\d+)", str(exc))
    return f"line {found.group(1) if found else max(1, len(text.splitlines()))}"


class _Section:
    """Typed access to one table of the mission file that remembers which keys were read."""

    def __init__(self, source: str, prefix: str, table: Any, allowed: set[str]):
        self.source = source
        self.prefix = prefix
        if not isinstance(table, dict):
            raise MissionError(source, prefix, "must be a table")
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise MissionError(source, self.key(unknown[0]), f"unknown key (allowed: {', '.join(sorted(allowed))})")
        self.table = table

    def key(self, name: str) -> str:
        return f"{self.prefix}.{name}" if self.prefix else name

    def error(self, name: str, problem: str) -> MissionError:
        return MissionError(self.source, self.key(name), problem)

    def number(self, name: str, default: float | None = None, *, low: float | None = None, high: float | None = None,
               positive: bool = False, integer: bool = False, ranged: bool = True) -> float:
        if name not in self.table:
            if default is None:
                raise self.error(name, "is required")
            return default
        value = self.table[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(name, f"must be a number, got {type(value).__name__} {value!r}")
        if integer and not isinstance(value, int):
            raise self.error(name, f"must be an integer, got {value!r}")
        if not is_finite(value):
            raise self.error(name, f"must be finite, got {value!r}")
        if positive and value <= 0:
            raise self.error(name, f"must be > 0, got {value!r}")
        if low is not None and value < low:
            raise self.error(name, f"must be >= {low}, got {value!r}")
        if high is not None and value > high:
            raise self.error(name, f"must be <= {high}, got {value!r}")
        if ranged:
            self.within_range(name, value)
        return value

    def within_range(self, name: str, value: float) -> None:
        """Refuse a value outside the key's physical range (PHYSICAL_RANGES); every number has one."""
        low, high, unit = PHYSICAL_RANGES[re.sub(r"\[\d+\]", "", self.key(name))]
        if not low <= value <= high:
            raise self.error(name, f"{value!r} is outside the physical range {low:g}..{high:g}{' ' + unit if unit else ''}"
                                   "; check the units")

    def optional_number(self, name: str, **limits: Any) -> float | None:
        return self.number(name, **limits) if name in self.table else None

    def choice(self, name: str, choices: tuple[Any, ...], default: Any = None) -> Any:
        if name not in self.table:
            if default is None:
                raise self.error(name, f"is required (one of {', '.join(map(str, choices))})")
            return default
        value = self.table[name]
        if not any(value == choice and type(value) is type(choice) for choice in choices):
            raise self.error(name, f"must be one of {', '.join(map(repr, choices))}, got {value!r}")
        return value

    def boolean(self, name: str, default: bool) -> bool:
        value = self.table.get(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"must be true or false, got {value!r}")
        return value

    def vector(self, name: str, lengths: tuple[int, ...], default: list[float] | None = None) -> np.ndarray:
        if name not in self.table:
            if default is None:
                raise self.error(name, "is required")
            return np.array(default, dtype=float)
        value = self.table[name]
        if not isinstance(value, list) or len(value) not in lengths:
            raise self.error(name, f"must be a list of {' or '.join(map(str, lengths))} numbers, got {value!r}")
        for item in value:
            if isinstance(item, bool) or not isinstance(item, (int, float)):
                raise self.error(name, f"must contain numbers only, got {item!r}")
            if not is_finite(item):
                raise self.error(name, f"must be finite, got {item!r}")
        if name != "weights" or all(item > 0 for item in value):  # a weight <= 0 is named by the field's own check
            for item in value:
                self.within_range(name, item)
        return np.array(value, dtype=float)

    def string(self, name: str, default: str | None = None) -> str | None:
        value = self.table.get(name, default)
        if value is not None and not isinstance(value, str):
            raise self.error(name, f"must be a string, got {value!r}")
        return value


def _sub(source: str, raw: dict, name: str, allowed: set[str]) -> _Section:
    return _Section(source, name, raw.get(name, {}), allowed)


def _field_term(section: _Section, kind: str) -> QuadraticField | GaussianField:
    other = {"quadratic": "amplitude", "gaussian": "offset"}[kind]
    if other in section.table:
        raise section.error(other, f"a {kind} field has no {other}; remove it (quadratic: offset, gaussian: amplitude)")
    center = section.vector("center", (2, 3))
    weights = section.vector("weights", (2, 3), [1.0] * center.size)
    if weights.size != center.size:
        raise section.error("weights", f"must have as many entries as center ({center.size})")
    if np.any(weights <= 0):
        raise section.error("weights", "must be > 0 (the field must have an isolated source)")
    if kind == "quadratic":
        return QuadraticField(center, weights, section.number("offset", 0.0))
    amplitude = section.number("amplitude", 1.0, positive=True)
    return GaussianField(center, weights, amplitude)


def _arena_grid(arena_min: np.ndarray, arena_max: np.ndarray, height: float) -> np.ndarray:
    """(41*41, 3) points spanning the arena's floor plan at the flight height, where the field is sampled."""
    grid = np.stack(np.meshgrid(np.linspace(arena_min[0], arena_max[0], 41), np.linspace(arena_min[1], arena_max[1], 41)), -1)
    return np.column_stack([grid.reshape(-1, 2), np.full(41 * 41, height)])


def _check_source(source: str, field_: ScalarField, arena_min: np.ndarray, arena_max: np.ndarray,
                  margin: float) -> None:
    """Refuse a source-seeking field without a source to find inside the arena (Remark 5.1: the sense says where it is)."""
    terms = field_.shape.terms if isinstance(field_.shape, SumField) else (field_.shape,)
    quadratic = [isinstance(term, QuadraticField) for term in terms]
    if field_.sense == "max" and any(quadratic):
        raise MissionError(source, "field.sense", "'max', but a quadratic term grows without bound: there is no maximum "
                                                  "to seek; use sense = 'min' or only Gaussian terms")
    if field_.sense == "min" and not any(quadratic):
        raise MissionError(source, "field.sense", "'min', but a Gaussian falls towards 0 far from its centre: there is "
                                                  "no minimum to seek; use sense = 'max'")
    centres = field_.sources()[:, :2]  # (K, 2)
    outside = np.any((centres < arena_min[:2] + margin) | (centres > arena_max[:2] - margin), axis=1)
    if np.any(outside):
        index = int(np.flatnonzero(outside)[0])
        key = f"field.terms[{index}].center" if isinstance(field_.shape, SumField) else "field.center"
        raise MissionError(source, key, f"the source {centres[index].tolist()} lies outside the arena "
                                        f"{arena_min[:2].tolist()}..{arena_max[:2].tolist()} (less its {margin} m geofence "
                                        "margin): the flock would be driven into the geofence; move it or enlarge the arena")


def _check_level_curve(section: _Section, kind: str, field_: ScalarField, psi_ref: float, arena_min: np.ndarray,
                       arena_max: np.ndarray, margin: float, heights: np.ndarray) -> None:
    """Refuse a psi_ref with no level curve in the arena (5.16), or one a monitoring flock (5.21) would follow out of it.

    At an extremum the "curve" is a point where the gradient vanishes and the direction along it is undefined.
    heights: the flight height of a planar mission, or the arena's heights a 3-D flock may reach for its surface.
    """
    values = np.concatenate([field_.value(_arena_grid(arena_min, arena_max, float(z))) for z in heights])  # (41*41*H,)
    low, high = float(values.min()), float(values.max())
    if not low < psi_ref < high:
        raise section.error("psi_ref", f"the field has no level curve at {psi_ref} inside the arena (it spans "
                                       f"{low:.3g}..{high:.3g} there, extremes excluded); pick a psi_ref between them")
    if kind != LEVEL_MONITORING:
        return
    inner_min = arena_min[:2] + margin
    inner_max = arena_max[:2] - margin
    edge = np.linspace(0.0, 1.0, 81)[:, None]  # (81, 1) along each wall of the geofence
    corners = np.array([inner_min, [inner_max[0], inner_min[1]], inner_max, [inner_min[0], inner_max[1]]])  # (4, 2)
    walls = np.concatenate([corners[k] + edge * (corners[(k + 1) % 4] - corners[k]) for k in range(4)])  # (324, 2)
    on_walls = np.concatenate([field_.value(np.column_stack([walls, np.full(len(walls), z)])) for z in heights])  # (324*H,)
    if on_walls.min() <= psi_ref <= on_walls.max():
        raise section.error("psi_ref", f"the level curve at {psi_ref} crosses the geofence (the field spans "
                                       f"{on_walls.min():.3g}..{on_walls.max():.3g} along it): a monitoring flock would "
                                       "follow it out of the arena; pick a level whose curve closes inside the arena")


def _parse_field(source: str, raw: dict, arena_min: np.ndarray, arena_max: np.ndarray, height: float) -> ScalarField:
    term_keys = {"kind", "center", "weights", "amplitude", "offset"}
    sec = _sub(source, raw, "field", term_keys | {"sense", "noise_snr_db", "terms"})
    kind = sec.choice("kind", ("quadratic", "gaussian", "sum"))
    if kind == "sum":
        terms_raw = sec.table.get("terms")
        if not isinstance(terms_raw, list) or not terms_raw:
            raise sec.error("terms", "a 'sum' field needs one or more [[field.terms]] tables")
        for extra in ("center", "weights", "amplitude", "offset"):
            if extra in sec.table:
                raise sec.error(extra, "belongs in the [[field.terms]] tables of a 'sum' field")
        terms = []
        for index, term in enumerate(terms_raw):
            term_sec = _Section(source, f"field.terms[{index}]", term, term_keys)
            terms.append(_field_term(term_sec, term_sec.choice("kind", ("quadratic", "gaussian"))))
        shape: QuadraticField | GaussianField | SumField = SumField(tuple(terms))
    else:
        if "terms" in sec.table:
            raise sec.error("terms", "only a 'sum' field has terms")
        shape = _field_term(sec, kind)
    default_sense = "max" if kind in ("gaussian", "sum") else "min"
    sense = sec.choice("sense", ("min", "max"), default_sense)
    snr = sec.optional_number("noise_snr_db")
    values = shape.value(_arena_grid(arena_min, arena_max, height))  # (41*41,) finite: PHYSICAL_RANGES bound the terms
    power = float(np.mean(values**2))
    return ScalarField(shape, sense, snr, power if power > 0 else 1.0)


def parse_mission(raw: dict, source: str, name: str, base_dir: Path | None) -> Mission:
    """Validate a parsed TOML document into a Mission; raises MissionError naming the key."""
    top = _Section(source, "", raw, {"mission", "field", "flocking", "arena", "safety", "sim", "agents", "firmware"})
    del top
    msec = _sub(source, raw, "mission", {
        "name", "description", "kind", "duration_s", "rate_hz", "takeoff_height_m", "takeoff_duration_s",
        "takeoff_hold_s", "land_duration_s", "dimension", "gradient", "hessian", "psi_ref", "speed", "navigation",
        "success",
    })
    kind = msec.choice("kind", MISSION_KINDS)
    duration = msec.number("duration_s", 60.0, positive=True, high=3600.0)
    rate = msec.number("rate_hz", 50.0, low=1.0, high=500.0)
    height = msec.number("takeoff_height_m", 0.5, low=0.1, high=10.0)
    takeoff_duration = msec.number("takeoff_duration_s", 3.0, positive=True, high=60.0)
    hold = msec.number("takeoff_hold_s", 20.0, low=takeoff_duration, high=600.0)
    land_duration = msec.number("land_duration_s", 3.0, positive=True, high=60.0)
    dimension = msec.choice("dimension", (2, 3), 2)
    gradient_mode = msec.choice("gradient", GRADIENT_MODES, "estimated")
    hessian_mode = msec.choice("hessian", HESSIAN_MODES, "identity")
    navigation = msec.choice("navigation", NAVIGATION_MODES, "per_agent")
    if hessian_mode == "estimated" and gradient_mode != "estimated":
        raise msec.error("hessian", "'estimated' needs mission.gradient = 'estimated' (both come from one fit)")
    psi_ref = msec.optional_number("psi_ref")
    speed = msec.number("speed", 0.0, low=0.0, high=5.0)
    if kind != SOURCE_SEEKING and psi_ref is None:
        raise msec.error("psi_ref", f"is required for a {kind} mission")
    if kind == LEVEL_MONITORING and speed <= 0:
        raise msec.error("speed", "a level_monitoring mission needs speed > 0 (the required speed alpha along the curve)")

    asec = _sub(source, raw, "arena", {"min", "max"})
    arena_min = asec.vector("min", (3,), [0.0, 0.0, 0.0])
    arena_max = asec.vector("max", (3,), [4.0, 3.0, 2.5])
    if np.any(arena_max - arena_min <= 0.2):
        raise asec.error("max", "must exceed arena.min by more than 0.2 m on every axis")
    if height <= arena_min[2]:
        raise msec.error("takeoff_height_m", f"must be above the arena floor (arena.min z = {arena_min[2]} m), got {height}")
    if height >= arena_max[2]:
        raise msec.error("takeoff_height_m", f"must be below the arena ceiling ({arena_max[2]} m)")

    field_ = _parse_field(source, raw, arena_min, arena_max, height)

    fsec = _sub(source, raw, "flocking", {"d", "r", "epsilon", "h", "a", "b", "c", "c1", "c2", "mu", "beta", "comm_range",
                                          "memory_s", "prior_weight", "alignment", "coupling", "switch"})
    d = fsec.number("d", positive=True)
    r = fsec.number("r", 1.5 * d, positive=True)
    if r < d:
        raise fsec.error("r", f"the interaction range r ({r}) must be >= the spacing d ({d})")
    epsilon = fsec.number("epsilon", 0.1, positive=True)
    h = fsec.number("h", 0.05, low=0.0, ranged=False)
    if not 0.0 < h < 1.0:
        raise fsec.error("h", f"the bump parameter must lie in (0, 1), got {h}")
    a = fsec.number("a", 5.0, positive=True)
    b = fsec.number("b", a, positive=True)
    if b < a:
        raise fsec.error("b", f"the action function needs 0 < a <= b, got a={a}, b={b}")
    comm = fsec.optional_number("comm_range", positive=True)
    flocking = FlockingParams(
        potential=PairPotential(d, r, epsilon, h, a, b),
        c=fsec.number("c", 0.3, low=0.0),
        c1=fsec.number("c1", 1.0, low=0.0),
        c2=fsec.number("c2", 1.0, low=0.0),
        comm_range=comm if comm is not None else float(np.linalg.norm(arena_max[:2] - arena_min[:2])),
        dimension=dimension,
        gradient=gradient_mode,
        hessian=hessian_mode,
        navigation=navigation,
    )
    mu = fsec.optional_number("mu", positive=True)
    beta = fsec.number("beta", 0.5, low=0.0)
    memory_s = fsec.optional_number("memory_s", low=0.0, high=60.0)
    prior_weight = fsec.number("prior_weight", 0.0, low=0.0)
    alignment = fsec.choice("alignment", ALIGNMENT_MODES, "velocity")
    if alignment == "reference" and (kind != LEVEL_MONITORING or navigation != "per_agent"):
        raise fsec.error("alignment", "'reference' matches velocities relative to each agent's own p_ref of (5.21): "
                                      "it needs mission.kind = 'level_monitoring' and navigation = 'per_agent'")
    coupling = fsec.choice("coupling", COUPLING_MODES, "measured")
    if coupling == "virtual" and (gradient_mode, hessian_mode) != ("estimated", "estimated"):
        raise fsec.error("coupling", "'virtual' carries each agent's reading and estimate from where it measured to "
                                     "its virtual position by its own fit's Taylor model (g + H (q - x)); it needs "
                                     f"mission.gradient = mission.hessian = 'estimated', got {gradient_mode!r} and "
                                     f"{hessian_mode!r}")

    ssec = _sub(source, raw, "safety", set(SafetyLimits.__dataclass_fields__))
    defaults = SafetyLimits()
    safety = SafetyLimits(**{
        key: ssec.number(key, getattr(defaults, key), positive=key != "geofence_margin_m", low=0.0)
        for key in SafetyLimits.__dataclass_fields__
    })
    _check_battery_limits(ssec, safety)
    if safety.min_separation_m >= d:
        raise ssec.error("min_separation_m", f"must be below the flocking spacing d ({d} m), got {safety.min_separation_m}")
    if 2 * safety.geofence_margin_m >= float(np.min(arena_max[:2] - arena_min[:2])):
        raise ssec.error("geofence_margin_m", "leaves no room inside the arena")
    if kind == LEVEL_MONITORING and speed >= safety.max_speed_mps:
        raise msec.error("speed", f"the speed along the curve ({speed} m/s) must be below safety.max_speed_mps "
                                  f"({safety.max_speed_mps} m/s), which caps every reference; lower it or raise the cap")
    if kind == SOURCE_SEEKING:
        _check_source(source, field_, arena_min, arena_max, safety.geofence_margin_m)
    else:
        heights = np.array([height]) if dimension == 2 else np.linspace(arena_min[2], arena_max[2], 25)
        _check_level_curve(msec, kind, field_, psi_ref, arena_min, arena_max, safety.geofence_margin_m, heights)
    flocking = FlockingParams(**{**flocking.__dict__, "max_speed": safety.max_speed_mps})
    lattice_switch = _parse_switch(source, fsec, kind, flocking.potential, (safety.min_separation_m, duration))

    sim = _parse_sim(source, raw, rate)

    agents_raw = raw.get("agents")
    if not isinstance(agents_raw, list) or not agents_raw:
        raise MissionError(source, "agents", "a mission needs one or more [[agents]] tables with a start position")
    starts, uris = [], []
    for index, agent in enumerate(agents_raw):
        sec = _Section(source, f"agents[{index}]", agent, {"start", "uri"})
        start = sec.vector("start", (2, 3))
        if start.size == 2:
            start = np.append(start, max(arena_min[2], 0.0))
        if abs(start[2]) > START_ON_FLOOR_M:
            raise sec.error("start", f"z = {start[2]} m is not on the floor: a drone takes off from where it stands, "
                                     f"so a start's z must lie within {START_ON_FLOOR_M} m of 0 (or be left out)")
        inner_min = arena_min + np.array([safety.geofence_margin_m, safety.geofence_margin_m, 0.0])
        inner_max = arena_max - np.array([safety.geofence_margin_m, safety.geofence_margin_m, 0.0])
        if np.any(start < inner_min) or np.any(start > inner_max):
            raise sec.error("start", f"{start.tolist()} lies outside the arena {arena_min.tolist()}..{arena_max.tolist()} "
                                     f"(less its {safety.geofence_margin_m} m geofence margin)")
        uri = sec.string("uri")
        if uri is not None and not uri.startswith(URI_SCHEMES):
            raise sec.error("uri", f"must start with one of {', '.join(URI_SCHEMES)}, got {uri!r}")
        same = [i for i, other in enumerate(uris) if other is not None and _same_drone(uri, other)] if uri else []
        if same:
            raise sec.error("uri", f"duplicate agent: {uri} is also agents[{same[0]}]; every drone needs its own URI")
        starts.append(start)
        uris.append(uri)
    starts_arr = np.array(starts)
    gaps = np.linalg.norm(starts_arr[:, None, :2] - starts_arr[None, :, :2], axis=-1)
    np.fill_diagonal(gaps, np.inf)
    if gaps.size and gaps.min() < safety.min_separation_m:
        i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
        raise MissionError(source, f"agents[{max(i, j)}].start",
                           f"within {gaps.min():.2f} m of agents[{min(i, j)}] (min_separation_m {safety.min_separation_m})")
    n = len(starts)
    if gradient_mode == "estimated" and n - 1 < minimum_neighbours(dimension, False):
        raise MissionError(source, "agents", f"{n} agents are too few to estimate the gradient in {dimension}-D "
                                             f"(each needs >= {minimum_neighbours(dimension, False)} neighbours); "
                                             "add agents or set mission.gradient = 'true'")
    if memory_s is None:
        alone = navigation == "per_agent" and gradient_mode == "estimated" and n <= dimension + 1
        memory_s = DEFAULT_MEMORY_S if alone else 0.0
    own_samples = OWN_SAMPLES if memory_s > 0 else 0
    if hessian_mode == "estimated" and n - 1 + own_samples < minimum_neighbours(dimension, True):
        raise msec.error("hessian", f"'estimated', but {n} agents are too few to fit a Hessian in {dimension}-D (each "
                                    f"needs >= {minimum_neighbours(dimension, True)} neighbours or own earlier readings, "
                                    "Algorithm 2): every agent would fly on the identity stand-in; use 'identity', add "
                                    "agents or set flocking.memory_s")
    flocking = FlockingParams(**{**flocking.__dict__, "memory_s": memory_s, "prior_weight": prior_weight,
                                 "peer_radio": sim.peer_radio, "alignment": alignment, "coupling": coupling})
    if mu is None:
        mu = default_mu(kind, field_, starts_arr, height, flocking.c + beta, safety.max_speed_mps, psi_ref)
    law = MissionLaw(kind, mu, beta, field_.sign * (psi_ref or 0.0), speed)
    wsec = _sub(source, raw, "firmware", {"params", "anchors"})
    params_file = _resolve(wsec, "params", DEFAULT_FLIGHT_PARAMS, base_dir)
    anchors_file = _resolve(wsec, "anchors", DEFAULT_ANCHORS, base_dir)
    params = load_param_file(params_file)
    check_params_against_firmware(params, params_file)
    check_params_against_bounds(params, params_file)
    anchors = load_anchors(anchors_file)
    check_params_against_anchors(params, params_file, anchors)
    for anchor_id in sim.faults.anchors_silent:
        if anchor_id not in anchors.ids:
            raise MissionError(source, "sim.faults.anchors_silent", f"anchor {anchor_id} is not in {anchors_file} "
                                                                    f"(its anchors: {', '.join(map(str, anchors.ids))})")
    if sim.agent_model == "crazyflie":
        low = anchors.positions.min(axis=0) - ANCHOR_HULL_TOLERANCE_M
        high = anchors.positions.max(axis=0) + ANCHOR_HULL_TOLERANCE_M
        for index, start in enumerate(starts_arr):
            if np.any(start[:2] < low[:2]) or np.any(start[:2] > high[:2]):
                raise MissionError(source, f"agents[{index}].start",
                                   f"{start.tolist()} lies outside the LPS anchors of {anchors_file} "
                                   f"(they span {np.round(low + ANCHOR_HULL_TOLERANCE_M, 2).tolist()}.."
                                   f"{np.round(high - ANCHOR_HULL_TOLERANCE_M, 2).tolist()}): no usable position fix")
    title = msec.string("name", name) or name
    msec.string("description")
    defaults = default_criteria(kind, n, d, field_.sources().shape[0], psi_ref, speed, safety.min_separation_m)
    success = _parse_success(source, msec.table.get("success", {}), defaults, duration, n)
    return Mission(title, source, kind, duration, rate, height, takeoff_duration, hold, land_duration, dimension,
                   field_, law, flocking, arena_min, arena_max, safety, sim, starts_arr, tuple(uris),
                   params_file, anchors_file, params, anchors, success, base_dir, raw, lattice_switch)


def _parse_switch(source: str, flocking: _Section, kind: str, potential: PairPotential,
                  limits: tuple[float, float]) -> LatticeSwitch | None:
    """[flocking.switch] (its presence turns it on): the d and r flown once every agent has been within level_error
    of Psi_ref for hold_s (cfswarm.lattice_switch); r defaults to d, the purely repulsive field of Mission II.
    limits: safety.min_separation_m, which d must exceed, and mission.duration_s, which hold_s must be under."""
    if "switch" not in flocking.table:
        return None
    sec = _Section(source, "flocking.switch", flocking.table["switch"], {"d", "r", "level_error", "hold_s"})
    d = sec.number("d", positive=True)
    r = sec.number("r", d, positive=True)
    level_error = sec.number("level_error", positive=True)
    hold_s = sec.number("hold_s", 1.0, low=0.0)
    if kind != LEVEL_TRACKING:  # after its values, so that a value out of its range is named by its own key
        raise MissionError(source, "flocking.switch", f"only a {LEVEL_TRACKING} mission switches its lattice (once the "
                                                      f"flock is on the level surface), not a {kind} one; remove it")
    if r < d:
        raise sec.error("r", f"the interaction range r ({r}) must be >= the spacing d ({d})")
    min_separation, duration = limits
    if min_separation >= d:
        raise sec.error("d", f"must be above safety.min_separation_m ({min_separation} m), got {d}")
    if hold_s >= duration:
        raise sec.error("hold_s", f"{hold_s} s is not under the flocking phase (mission.duration_s = {duration} s): "
                                  "the lattice could never switch; shorten it or fly longer")
    return LatticeSwitch(PairPotential(d, r, potential.epsilon, potential.h, potential.a, potential.b), level_error,
                         hold_s)


def _parse_success(source: str, table: Any, defaults: SuccessCriteria, duration: float, n: int) -> SuccessCriteria:
    """[mission.success]: bounds over the defaults of the mission kind; `false` drops a criterion.

    A window given longer than the flocking phase could never be judged, so it is refused here.
    """
    sec = _Section(source, "mission.success", table, set(CRITERIA_KEYS))
    values = {}
    for key in CRITERIA_KEYS:
        if sec.table.get(key) is False:
            if key == "window_s":
                raise sec.error(key, "the window cannot be left out; give the seconds at the end of the flock to judge")
            values[key] = None
            continue
        default = getattr(defaults, key)
        if key == "window_s" and key not in sec.table:
            values[key] = min(default, duration)  # a short flight (--duration) is judged over all of it
        elif key not in sec.table:
            values[key] = default
        elif key in ("sources", "geofence_interventions"):
            values[key] = int(sec.number(key, integer=True, low=0, high=n if key == "sources" else 1e6))
        elif key == "connected_fraction":
            values[key] = sec.number(key, low=0.0, high=1.0)
        else:
            values[key] = sec.number(key, low=0.0, high=1e6, positive=key == "window_s")
    if values["window_s"] > duration:
        raise sec.error("window_s", f"{values['window_s']} s is longer than the flocking phase (mission.duration_s = "
                                    f"{duration} s): the mission could never be judged; shorten the window or fly longer")
    if (values["distance_min_m"] is not None and values["distance_max_m"] is not None
            and values["distance_min_m"] > values["distance_max_m"]):
        raise sec.error("distance_min_m", f"{values['distance_min_m']} m is above distance_max_m "
                                          f"({values['distance_max_m']} m): no flight could meet both")
    if (values["curve_speed_mps"] is None) != (values["curve_speed_tolerance_mps"] is None):
        raise sec.error("curve_speed_tolerance_mps", "give both curve_speed_mps and curve_speed_tolerance_mps, or neither")
    return SuccessCriteria(**values)


def default_mu(kind: str, field_: ScalarField, starts: np.ndarray, height: float, damping: float, max_speed: float,
               psi_ref: float | None) -> float:
    """mu that drives the agents at 3/4 of the speed cap from their starts: mu |dPsi| / (c + beta) = 0.75 max_speed.

    The navigation term of (5.11) is mu |grad Psi| (of (5.16)/(5.21): mu |Psi - Psi_ref| |grad Psi|),
    the median over the starts, and (c + beta) v damps it (beta with the identity Hessian).
    """
    points = np.column_stack([starts[:, :2], np.full(starts.shape[0], height)])
    pull = np.linalg.norm(field_.gradient(points)[:, :2], axis=1)
    if kind != SOURCE_SEEKING:
        pull = pull * np.abs(field_.value(points) - psi_ref)
    scale = float(np.median(pull))
    return 0.75 * max_speed * max(damping, 0.1) / scale if scale > 0 else 1.0


def _resolve(section: _Section, name: str, default: Path, base_dir: Path | None) -> Path:
    value = section.string(name)
    if value is None:
        return default
    path = Path(value)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    if not path.exists():
        raise section.error(name, f"file {path} does not exist; paths are relative to the mission file")
    if not path.is_file():
        raise section.error(name, f"{path} is not a file; give the path of the {name} file itself")
    return path


LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "::1", "[::1]")


def _same_drone(uri: str, other: str) -> bool:
    """Whether two URIs name one drone: radio addresses are hex, so radio URIs compare without case, and a UDP
    host is compared by name without case, every loopback spelling (localhost, 127.x.y.z, ::1) as one."""
    if uri.startswith("radio://") and other.startswith("radio://"):
        return uri.lower() == other.lower()
    if uri.startswith("udp://") and other.startswith("udp://"):
        return _udp_endpoint(uri) == _udp_endpoint(other)
    return uri == other


def _udp_endpoint(uri: str) -> tuple[str, str]:
    """(host, port) of a udp:// URI, the host lower-cased and every loopback address as "loopback"."""
    host, _, port = uri[len("udp://"):].rstrip("/").rpartition(":")
    host = host.lower()
    if host in LOOPBACK_HOSTS or re.fullmatch(r"127(\.\d{1,3}){3}", host):
        host = "loopback"
    return host, port


def _check_battery_limits(section: _Section, safety: SafetyLimits) -> None:
    """Battery limits a Crazyflie 2.1's 1S LiPo can meet (firmware_params/crazyflie_2_1.yaml): a full cell passes
    preflight, the in-flight limit lies between the firmware's shutdown voltage and the preflight one."""
    cell = load_crazyflie_constants()
    full_v = float(cell.battery_ocv_v.max())
    if safety.preflight_battery_v > full_v:
        raise section.error("preflight_battery_v", f"{safety.preflight_battery_v} V is above a full battery ({full_v} V): "
                                                   "no drone would pass preflight; lower it")
    if safety.min_battery_v >= safety.preflight_battery_v:
        raise section.error("min_battery_v", f"{safety.min_battery_v} V must be below safety.preflight_battery_v "
                                             f"({safety.preflight_battery_v} V): a drone would be landed as soon as it took off")
    if safety.min_battery_v <= cell.battery_critical_v:
        raise section.error("min_battery_v", f"{safety.min_battery_v} V must be above the firmware's shutdown voltage "
                                             f"({cell.battery_critical_v} V): a drone would switch off in flight before "
                                             "the ground station lands it")


def _parse_sim(source: str, raw: dict, tick_hz: float) -> SimConfig:
    sec = _sub(source, raw, "sim", {"agent_model", "seed", "position_noise_m", "lps_noise", "imu_noise", "faults",
                                    "peer_radio", "radio_budget"})
    seed = int(sec.number("seed", 1, integer=True, low=0))
    faults_sec = _Section(source, "sim.faults", sec.table.get("faults", {}), {
        "setpoint_loss", "telemetry_loss", "latency_s", "lps_outlier_rate", "lps_outages", "drone_lost", "battery_start_v",
        "firmware_version", "loco_deck", "anchors_silent", "param_values"})
    outages = []
    raw_outages = faults_sec.table.get("lps_outages", [])
    if not isinstance(raw_outages, list):
        raise faults_sec.error("lps_outages", "must be a list of [start_s, end_s] windows")
    for index, window in enumerate(raw_outages):
        if (not isinstance(window, list) or len(window) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and is_finite(v) for v in window)
                or not 0 <= window[0] < window[1]):
            raise faults_sec.error(f"lps_outages[{index}]", f"must be [start_s, end_s] with 0 <= start < end, got {window!r}")
        for value in window:
            faults_sec.within_range(f"lps_outages[{index}]", value)
        outages.append((float(window[0]), float(window[1])))
    losses = []
    raw_losses = faults_sec.table.get("drone_lost", [])
    if not isinstance(raw_losses, list):
        raise faults_sec.error("drone_lost", "must be a list of {agent, t, kind} tables ([[sim.faults.drone_lost]])")
    agents = raw.get("agents") if isinstance(raw.get("agents"), list) else []
    for index, loss in enumerate(raw_losses):
        lsec = _Section(source, f"sim.faults.drone_lost[{index}]", loss, {"agent", "t", "kind"})
        agent = int(lsec.number("agent", integer=True, low=0))
        if agent >= len(agents):
            raise lsec.error("agent", f"no agent {agent}: the mission has {len(agents)} agents (0-based)")
        if any(earlier.agent == agent for earlier in losses):
            raise lsec.error("agent", f"agent {agent} is already lost by an earlier [[sim.faults.drone_lost]]; keep one")
        losses.append(DroneLoss(agent, lsec.number("t", low=0.0), lsec.choice("kind", ("link", "power"), "link")))
    faults = FaultPlan(
        setpoint_loss=faults_sec.number("setpoint_loss", 0.0, low=0.0, high=1.0),
        telemetry_loss=faults_sec.number("telemetry_loss", 0.0, low=0.0, high=1.0),
        latency_s=faults_sec.number("latency_s", 0.0, low=0.0, high=1.0),
        lps_outlier_rate=faults_sec.number("lps_outlier_rate", 0.0, low=0.0, high=1.0),
        lps_outages=tuple(outages),
        drone_lost=tuple(losses),
        battery_start_v=faults_sec.optional_number("battery_start_v", low=2.5, high=4.4),
        **_parse_preflight_faults(source, faults_sec),
    )
    return SimConfig(
        agent_model=sec.choice("agent_model", AGENT_MODELS, "crazyflie"),
        seed=seed,
        position_noise_m=sec.number("position_noise_m", 0.0, low=0.0, high=1.0),
        lps_noise=sec.boolean("lps_noise", True),
        imu_noise=sec.boolean("imu_noise", True),
        faults=faults,
        peer_radio=_parse_peer_radio(source, sec, seed, tick_hz),
        radio_budget=sec.boolean("radio_budget", False),
    )


def _parse_preflight_faults(source: str, faults: _Section) -> dict[str, Any]:
    """The [sim.faults] keys that present a preflight failure to cfswarm doctor: an old release, no Loco deck,
    silent anchors (checked against the anchor file later), params booting with other values."""
    version = faults.string("firmware_version")
    if version is not None and not RELEASE_PATTERN.fullmatch(version):
        raise faults.error("firmware_version", f"must be a release as the firmware names it (YYYY.MM or YYYY.MM.P, "
                                               f"e.g. 2025.12.1), got {version!r}")
    silent = faults.table.get("anchors_silent", [])
    if (not isinstance(silent, list)
            or not all(isinstance(a, int) and not isinstance(a, bool) and 0 <= a <= 255 for a in silent)):
        raise faults.error("anchors_silent", f"must be a list of anchor ids 0..255, got {silent!r}")
    if len(set(silent)) != len(silent):
        raise faults.error("anchors_silent", f"names an anchor twice: {silent!r}")
    values = faults.table.get("param_values", {})
    if not isinstance(values, dict):
        raise faults.error("param_values", "must be a table of param = value (e.g. param_values = {\"stabilizer.controller\" = 2})")
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
            raise faults.error(f"param_values.{name}", f"must be a finite number, got {value!r}")
        try:
            check_params_against_firmware({name: value}, source)
        except ConfigError as exc:
            raise faults.error(f"param_values.{name}", exc.problem) from None
    return {"firmware_version": version, "loco_deck": faults.boolean("loco_deck", True),
            "anchors_silent": tuple(silent), "param_values": tuple((str(n), float(v)) for n, v in values.items())}


def _parse_peer_radio(source: str, sim: _Section, seed: int, tick_hz: float) -> PeerRadioConfig | None:
    """[sim.peer_radio] (its presence turns it on): the P2P channel's broadcast rate, latency and loss."""
    if "peer_radio" not in sim.table:
        return None
    sec = _Section(source, "sim.peer_radio", sim.table["peer_radio"], {"rate_hz", "latency_s", "loss"})
    rate = sec.number("rate_hz", DEFAULT_RATE_HZ, positive=True)
    if rate > tick_hz:
        raise sec.error("rate_hz", f"{rate} Hz is above the control rate (mission.rate_hz = {tick_hz} Hz): a drone "
                                   "broadcasts what it measured at a tick, at most once per tick; lower it")
    loss = sec.number("loss", DEFAULT_LOSS, low=0.0)
    if loss >= 1.0:
        raise sec.error("loss", f"must be below 1, got {loss!r}: with every packet lost no agent ever hears a "
                                "neighbour and the gradient cannot be estimated")
    latency = sec.number("latency_s", DEFAULT_LATENCY_S, low=0.0, high=1.0)
    return PeerRadioConfig(rate_hz=rate, latency_s=latency, loss=loss, seed=seed)
