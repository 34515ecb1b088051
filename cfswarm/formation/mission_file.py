"""The formation mission file (kind "formation_leader_follower"): offsets, graph, leader path, obstacles, validated.

Like every mission file it is TOML checked before anything flies: an unknown key, a wrong type, a
non-finite number or an impossible value (a leader that listens to someone, a follower the leader's
information cannot reach, two agents at one offset) is a MissionError naming the key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from cfswarm.formation.leader_path import LeaderPath
from cfswarm.formation.network import DESIGNS
from cfswarm.formation.obstacles import Obstacles
from cfswarm.lpv.formation_graph import FormationGraph, ModalDecomposition
from cfswarm.mission import BUILTIN_DIR, MissionError, read_mission_toml

FORMATION_KIND = "formation_leader_follower"
FORMATION_PREFIX = "formation-"  # built-in formation missions: cfswarm/missions/formation-*.toml
MAX_AGENTS = 64
MAX_OBSTACLES = 64
MAX_WAYPOINTS = 256
MAX_DURATION_S = 3600.0
TOP_KEYS = {"mission", "formation", "leader", "obstacles", "success", "sim"}


@dataclass(frozen=True)
class FormationCriteria:
    """Success: no follower closer than min_obstacle_clearance_m to a disc, no two followers closer than min_separation_m,
    and the l2 norm of the formation error at the end below final_formation_error_m."""

    min_obstacle_clearance_m: float
    min_separation_m: float
    final_formation_error_m: float


@dataclass(frozen=True)
class FormationMission:
    """A validated formation mission; `raw` is the file's table, recorded with the flight."""

    name: str
    source: str
    description: str
    design: str
    duration_s: float
    graph: FormationGraph
    offsets: np.ndarray  # (N, 2) formation offsets h_i (m)
    leader: int  # 0-based
    path: LeaderPath
    obstacles: Obstacles
    start_spread_m: float
    heading_spread_rad: float
    position_noise_m: float
    success: FormationCriteria
    seed: int
    raw: dict

    @property
    def n_agents(self) -> int:
        return self.offsets.shape[0]

    def with_overrides(self, *, seed: int | None = None, duration_s: float | None = None,
                       design: str | None = None) -> "FormationMission":
        """The mission with the command line's seed, duration or design, recorded in its raw table too."""
        raw = {key: dict(value) if isinstance(value, dict) else value for key, value in self.raw.items()}
        out = self
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
                raise MissionError("--seed", None, f"must be a non-negative integer below 2^63, got {seed!r}")
            raw.setdefault("sim", {})["seed"] = seed
            out = replace(out, seed=seed)
        if duration_s is not None:
            if not 0 < duration_s <= MAX_DURATION_S:
                raise MissionError("--duration", None, f"must be in (0, {MAX_DURATION_S:g}] s, got {duration_s}")
            raw["mission"]["duration_s"] = duration_s
            out = replace(out, duration_s=float(duration_s))
        if design is not None:
            raw["mission"]["design"] = design
            out = replace(out, design=design)
        return replace(out, raw=raw)


def resolve(name_or_path: str | Path) -> Path | None:
    """The file a --mission value names (a built-in formation mission by name, or a path), None if there is none."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists() and (BUILTIN_DIR / f"{path.name}.toml").exists():
        path = BUILTIN_DIR / f"{path.name}.toml"
    return path if path.is_file() else None


def builtin_formation_missions() -> list[str]:
    """Names of the formation missions shipped with cfswarm."""
    return sorted(path.stem for path in BUILTIN_DIR.glob(f"{FORMATION_PREFIX}*.toml"))


def is_formation_mission(name_or_path: str | Path) -> bool:
    """Whether --mission names a formation mission: a built-in formation-* or a file whose mission.kind says so."""
    path = resolve(name_or_path)
    if path is None:
        return False
    if path.parent == BUILTIN_DIR and path.stem.startswith(FORMATION_PREFIX):
        return True
    try:
        with open(path, "rb") as handle:  # a peek at the kind: at most the first megabyte of whatever the file is
            raw = tomllib.loads(handle.read(1_000_000).decode("utf-8", errors="replace"))
    except (tomllib.TOMLDecodeError, OSError, RecursionError):
        return False  # the flocking loader reports what is wrong with it
    mission = raw.get("mission")
    return isinstance(mission, dict) and mission.get("kind") == FORMATION_KIND


def load_formation_mission(name_or_path: str | Path) -> FormationMission:
    """Read and validate a formation mission file (built-in name or path)."""
    path = resolve(name_or_path)
    if path is None:
        raise MissionError(name_or_path, None, f"no such mission file (built-in formation missions: "
                                               f"{', '.join(builtin_formation_missions())})")
    return parse_formation_mission(read_mission_toml(path), str(path), path.stem)


class _Table:
    """One table of the file: refuses unknown keys and checks each value it hands out."""

    def __init__(self, source: str, prefix: str, table: Any, allowed: set[str]):
        if not isinstance(table, dict):
            raise MissionError(source, prefix, "must be a table")
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise MissionError(source, f"{prefix}.{unknown[0]}", f"unknown key (allowed: {', '.join(sorted(allowed))})")
        self.source, self.prefix, self.table = source, prefix, table

    def error(self, name: str, problem: str) -> MissionError:
        return MissionError(self.source, f"{self.prefix}.{name}", problem)

    def number(self, name: str, default: float | None = None, low: float | None = None, high: float | None = None,
               strict_low: bool = False) -> float:
        value = self.table.get(name, default)
        if value is None:
            raise self.error(name, "is required")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise self.error(name, f"must be a finite number, got {value!r}")
        if low is not None and (value < low or (strict_low and value == low)):
            raise self.error(name, f"must be {'>' if strict_low else '>='} {low:g}, got {value}")
        if high is not None and value > high:
            raise self.error(name, f"must be <= {high:g}, got {value}")
        return float(value)

    def points(self, name: str, most: int, default: list | None = None) -> np.ndarray:
        """(K, 2) a list of [x, y] pairs of finite numbers (m), at most `most`."""
        value = self.table.get(name, default)
        if value is None:
            raise self.error(name, "is required: a list of [x, y] pairs")
        if not isinstance(value, list) or len(value) > most:
            raise self.error(name, f"must be a list of at most {most} [x, y] pairs")
        for k, point in enumerate(value):
            if (not isinstance(point, list) or len(point) != 2
                    or any(isinstance(c, bool) or not isinstance(c, (int, float)) or not np.isfinite(c) or abs(c) > 1e4
                           for c in point)):
                raise self.error(f"{name}[{k}]", f"must be [x, y], two finite numbers within 1e4 m, got {point!r}")
        return np.array(value, dtype=float).reshape(-1, 2)


def _graph(table: _Table, n: int, leader: int) -> FormationGraph:
    """The neighbours lists (agents numbered from 1), default Figure 4.6's from firmware_params/lpv/formation.yaml."""
    rows = table.table.get("neighbours")
    if rows is None:
        from cfswarm.lpv.formation_design import load_formation_design

        graph = load_formation_design().graph
        if graph.n_agents != n:
            raise table.error("neighbours", f"not given, and Figure 4.6's graph has {graph.n_agents} agents, "
                                            f"the offsets {n}: give one list of neighbours per agent")
    else:
        if not isinstance(rows, list) or len(rows) != n:
            raise table.error("neighbours", f"must hold one list of neighbours per agent ({n}, as the offsets)")
        parsed = []
        for agent, row in enumerate(rows, start=1):
            if not isinstance(row, list) or any(isinstance(j, bool) or not isinstance(j, int) for j in row):
                raise table.error(f"neighbours[{agent - 1}]", f"must be a list of agent numbers 1..{n}, got {row!r}")
            parsed.append(tuple(j - 1 for j in row))
        try:
            graph = FormationGraph(tuple(parsed))
        except ValueError as exc:
            raise table.error("neighbours", str(exc)) from None
    if graph.neighbours[leader]:
        raise table.error("neighbours", f"the leader (agent {leader + 1}) must listen to nobody (its row of L zero), "
                                        f"it lists {[j + 1 for j in graph.neighbours[leader]]}")
    if graph.leaders != (leader,):
        others = [i + 1 for i in graph.leaders if i != leader]
        raise table.error("neighbours", f"agent {others[0]} listens to nobody: only the leader may")
    followers = [i for i in range(n) if i != leader]
    reduced = graph.laplacian()[np.ix_(followers, followers)]
    if np.min(np.abs(np.linalg.eigvals(reduced))) < 1e-9:
        raise table.error("neighbours", "some follower hears the leader through nobody (lambda_2 = 0): connect it")
    try:
        ModalDecomposition.of(graph.laplacian())
    except ValueError as exc:
        raise table.error("neighbours", f"{exc}") from None
    return graph


def parse_formation_mission(raw: dict, source: str, name: str) -> FormationMission:
    """Validate a formation mission's tables (see the module docstring)."""
    unknown = sorted(set(raw) - TOP_KEYS)
    if unknown:
        raise MissionError(source, unknown[0], f"unknown table (allowed: {', '.join(sorted(TOP_KEYS))})")
    for required in ("mission", "formation", "leader"):
        if required not in raw:
            raise MissionError(source, required, "missing table")
    msec = _Table(source, "mission", raw["mission"], {"name", "description", "kind", "design", "duration_s"})
    if msec.table.get("kind") != FORMATION_KIND:
        raise msec.error("kind", f"must be {FORMATION_KIND!r} in a formation mission, got {msec.table.get('kind')!r}")
    design = msec.table.get("design")
    if design not in DESIGNS:
        raise msec.error("design", f"must be one of {', '.join(DESIGNS)}, got {design!r}")
    for key in ("name", "description"):
        if key in msec.table and not isinstance(msec.table[key], str):
            raise msec.error(key, f"must be text, got {msec.table[key]!r}")
    fsec = _Table(source, "formation", raw["formation"],
                  {"offsets", "neighbours", "start_spread_m", "heading_spread_rad", "position_noise_m"})
    offsets = fsec.points("offsets", MAX_AGENTS)
    n = offsets.shape[0]
    if n < 2:
        raise fsec.error("offsets", f"a formation needs at least 2 agents, got {n}")
    gaps = np.linalg.norm(offsets[:, None] - offsets[None], axis=-1) + np.eye(n) * 1e9
    if gaps.min() < 0.1:
        i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
        raise fsec.error("offsets", f"agents {i + 1} and {j + 1} are {gaps[i, j]:.3f} m apart in the formation (at least 0.1 m)")
    lsec = _Table(source, "leader", raw["leader"], {"agent", "waypoints", "speed_mps", "hold_s"})
    agent = lsec.table.get("agent")
    if isinstance(agent, bool) or not isinstance(agent, int) or not 1 <= agent <= n:
        raise lsec.error("agent", f"must be an agent number 1..{n}, got {agent!r}")
    leader = agent - 1
    graph = _graph(fsec, n, leader)
    waypoints = lsec.points("waypoints", MAX_WAYPOINTS)
    if waypoints.shape[0] < 2:
        raise lsec.error("waypoints", "the path needs at least 2 waypoints")
    if np.any(np.linalg.norm(np.diff(waypoints, axis=0), axis=1) < 1e-6):
        raise lsec.error("waypoints", "two consecutive waypoints coincide")
    path = LeaderPath(waypoints, lsec.number("speed_mps", low=0.0, high=1.0, strict_low=True),
                      lsec.number("hold_s", 20.0, low=0.0, high=MAX_DURATION_S))
    osec = _Table(source, "obstacles", raw.get("obstacles", {}),
                  {"centers", "radii", "gain", "influence_m", "max_accel_mps2"})
    centers = osec.points("centers", MAX_OBSTACLES, default=[])
    radii = osec.table.get("radii", [])
    if (not isinstance(radii, list) or len(radii) != centers.shape[0]
            or any(isinstance(r, bool) or not isinstance(r, (int, float)) or not np.isfinite(r) or not 0 < r <= 100
                   for r in radii)):
        raise osec.error("radii", f"must list one radius in (0, 100] m per center ({centers.shape[0]}), got {radii!r}")
    obstacles = Obstacles(centers, np.array(radii, dtype=float), osec.number("gain", 0.1, low=0.0),
                          osec.number("influence_m", 0.8, low=0.0, high=100.0, strict_low=True),
                          osec.number("max_accel_mps2", 2.0, low=0.0, high=100.0, strict_low=True))
    duration = msec.number("duration_s", path.end_time + 20.0, low=0.0, high=MAX_DURATION_S, strict_low=True)
    ssec = _Table(source, "success", raw.get("success", {}),
                  {"min_obstacle_clearance_m", "min_separation_m", "final_formation_error_m"})
    success = FormationCriteria(ssec.number("min_obstacle_clearance_m", 0.0, low=-100.0, high=100.0),
                                ssec.number("min_separation_m", 0.1, low=0.0, high=100.0),
                                ssec.number("final_formation_error_m", 1.0, low=0.0, strict_low=True))
    simsec = _Table(source, "sim", raw.get("sim", {}), {"seed"})
    seed = simsec.table.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise simsec.error("seed", f"must be a non-negative integer, got {seed!r}")
    return FormationMission(
        name=str(msec.table.get("name", name)), source=source, description=str(msec.table.get("description", "")),
        design=design, duration_s=duration, graph=graph, offsets=offsets, leader=leader, path=path,
        obstacles=obstacles,
        start_spread_m=fsec.number("start_spread_m", 0.3, low=0.0, high=10.0),
        heading_spread_rad=fsec.number("heading_spread_rad", 0.3, low=0.0, high=float(np.pi)),
        position_noise_m=fsec.number("position_noise_m", 0.0, low=0.0, high=1.0),
        success=success, seed=seed, raw=raw,
    )
