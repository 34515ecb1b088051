"""A flight record (Arrow table, one row per tick and agent) read back as the scene and Ticks the visualization logs.

Replay goes through exactly the logging code a live flight uses: the record's rows become Tick
objects again. The record does not store the sigma-adjacency, so it is recomputed from the
recorded positions with the mission's flocking parameters (5.6), as the filter computed it, in
the flock phase (the only one in which the filter runs).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from cfswarm.graph import neighbour_pairs
from cfswarm.mission import Mission
from cfswarm.record import ATTITUDE_COLUMNS, recorded_mission
from cfswarm.swarm_state import LinkHealth, References, SwarmState
from cfswarm.tick_record import Event, Tick

FLOCK_PHASE = "flock"  # the only phase in which the flocking filter runs and the interaction graph exists
REQUIRED_COLUMNS = (
    "t", "agent", "phase", "x", "y", "z", "vx", "vy", "vz", "ref_x", "ref_y", "ref_z", "ref_vx", "ref_vy", "ref_vz",
    "ref_ax", "ref_ay", "ref_az", "psi", "grad_x", "grad_y", "grad_z", "true_grad_x", "true_grad_y", "true_grad_z",
    "lambda2", "min_separation",
)


class RecordLayoutError(ValueError):
    """A flight record the visualization cannot replay (missing columns, ticks with missing drones)."""


def scene_arguments(mission: Mission, simulated: bool) -> dict:
    """RerunViz keyword arguments (everything but the target) for a mission, live or replayed."""
    return dict(
        n_agents=mission.n_agents,
        arena_min=mission.arena_min,
        arena_max=mission.arena_max,
        anchors=mission.anchors,
        field=mission.field,
        psi_ref=mission.psi_ref,
        sources=mission.field.sources(),
        mission_name=mission.name,
        simulated=simulated,
        agent_model=mission.sim.agent_model if simulated else "crazyflie",
        faults=mission.sim.faults if simulated else None,
    )


def record_scene(table: pa.Table, mission: dict) -> dict:
    """RerunViz keyword arguments for a recorded flight; checks the record's layout."""
    _check_columns(table)
    parsed = recorded_mission(mission, "<flight record>")
    if _agent_count(table) != parsed.n_agents:
        raise RecordLayoutError(f"the record has {_agent_count(table)} drones, its mission {parsed.n_agents}")
    simulated = "true_x" in table.column_names and not bool(np.all(np.isnan(_floats(table, "true_x"))))
    return scene_arguments(parsed, simulated)


def record_ticks(table: pa.Table, mission: dict) -> Iterator[Tick]:
    """The record's ticks, in order, as Ticks (one per distinct t, all N agents in agent order)."""
    _check_columns(table)
    parsed = recorded_mission(mission, "<flight record>")
    potential = parsed.flocking.potential
    m = parsed.dimension
    n = _agent_count(table)
    ticks = table.num_rows // n

    def block(*names: str) -> np.ndarray:
        """Columns as one array (T, N, len(names)) or (T, N) for a single name."""
        stacked = np.stack([_floats(table, name) for name in names], axis=-1).reshape(ticks, n, len(names))
        return stacked[..., 0] if len(names) == 1 else stacked

    t = block("t")[:, 0]
    positions = block("x", "y", "z")
    velocities = block("vx", "vy", "vz")
    ref_p, ref_v, ref_a = block("ref_x", "ref_y", "ref_z"), block("ref_vx", "ref_vy", "ref_vz"), block("ref_ax", "ref_ay", "ref_az")
    gradient = block("grad_x", "grad_y", "grad_z")
    true_gradient = block("true_grad_x", "true_grad_y", "true_grad_z")
    psi = block("psi")
    lambda2 = block("lambda2")[:, 0]
    min_separation = block("min_separation")[:, 0]
    truth = block("true_x", "true_y", "true_z") if "true_x" in table.column_names else np.full((ticks, n, 3), np.nan)
    attitudes = block(*ATTITUDE_COLUMNS) if set(ATTITUDE_COLUMNS) <= set(table.column_names) else np.full((ticks, n, 4), np.nan)
    valid = _column(table, "valid", np.isfinite(positions).all(axis=-1).ravel()).astype(bool).reshape(ticks, n)
    battery = block("vbat") if "vbat" in table.column_names else np.full((ticks, n), np.nan)
    latency = block("latency_s") if "latency_s" in table.column_names else np.full((ticks, n), np.nan)
    loss = block("loss") if "loss" in table.column_names else np.full((ticks, n), np.nan)
    link_ok = _column(table, "link_ok", np.ones(table.num_rows, dtype=bool)).astype(bool).reshape(ticks, n)
    phases = np.asarray(table.column("phase").to_numpy(zero_copy_only=False), dtype=object).reshape(ticks, n)[:, 0]
    events = _events(table, t, n, ticks)

    for k in range(ticks):  # one Tick per recorded tick; every step inside is over all agents at once
        has_truth = not np.isnan(truth[k]).all()
        state = SwarmState(
            t=float(t[k]), positions=positions[k], velocities=velocities[k], valid=valid[k], psi=psi[k],
            true_positions=truth[k] if has_truth else None,
            true_attitudes=None if np.isnan(attitudes[k]).all() else attitudes[k],
        )
        health = None
        if not np.isnan(battery[k]).all():
            health = LinkHealth(battery_v=battery[k], link_ok=link_ok[k], latency_p95_s=latency[k], packet_loss=loss[k])
        adjacency = np.zeros((n, n))
        if phases[k] == FLOCK_PHASE:
            index = np.flatnonzero(valid[k])
            pairs = neighbour_pairs(positions[k, index, :m], potential.r)  # (P, 2) among valid agents
            weights = potential.adjacency(positions[k, index[pairs[:, 1]], :m] - positions[k, index[pairs[:, 0]], :m])
            adjacency[index[pairs[:, 0]], index[pairs[:, 1]]] = weights
            adjacency[index[pairs[:, 1]], index[pairs[:, 0]]] = weights
        yield Tick(
            t=float(t[k]), phase=str(phases[k]), state=state, references=References(ref_p[k], ref_v[k], ref_a[k]),
            gradient=gradient[k], true_gradient=true_gradient[k], adjacency=adjacency, lambda2=float(lambda2[k]),
            min_separation=float(min_separation[k]), health=health, events=events.get(k, ()),
        )


def _check_columns(table: pa.Table) -> None:
    missing = [name for name in REQUIRED_COLUMNS if name not in table.column_names]
    if missing:
        raise RecordLayoutError(
            f"the flight record lacks the column(s) {', '.join(missing)}; it was written by an incompatible "
            "cfswarm version, replay it with that version"
        )


def _agent_count(table: pa.Table) -> int:
    """N: the number of distinct agents; every tick must hold all of them, in agent order."""
    if table.num_rows == 0:
        raise RecordLayoutError("the flight record has no rows; nothing was recorded before it ended")
    agents = np.asarray(table.column("agent").to_numpy(), dtype=int)
    n = int(agents.max()) + 1
    if agents.size % n or not np.array_equal(agents.reshape(-1, n), np.broadcast_to(np.arange(n), (agents.size // n, n))):
        raise RecordLayoutError(
            "the flight record has ticks without a row for every drone (or rows out of agent order); "
            "it is not a cfswarm record, or it was edited"
        )
    return n


def _floats(table: pa.Table, name: str) -> np.ndarray:
    return np.asarray(table.column(name).to_numpy(zero_copy_only=False), dtype=float)


def _column(table: pa.Table, name: str, default: np.ndarray) -> np.ndarray:
    if name not in table.column_names:
        return default
    return np.asarray(table.column(name).to_numpy(zero_copy_only=False))


def _events(table: pa.Table, t: np.ndarray, n: int, ticks: int) -> dict[int, tuple[Event, ...]]:
    """Events of the `event` column ("level: text" lines) by tick index.

    The recorder writes an event on its drone's row and a swarm-wide event on row 0, so an event
    on drone 0's row is read as swarm-wide: the record cannot tell the two apart.
    """
    if "event" not in table.column_names:
        return {}
    column = table.column("event")
    carries = pc.fill_null(pc.not_equal(column, ""), False).to_numpy(zero_copy_only=False)
    rows = np.flatnonzero(carries)  # only the few rows that carry events
    cells = column.take(pa.array(rows)).to_pylist()
    out: dict[int, list[Event]] = {}
    for row, cell in zip(rows.tolist(), cells):
        k, agent = divmod(row, n)
        for line in cell.split("\n"):
            level, sep, text = line.partition(": ")
            if not sep:
                level, text = "info", line
            out.setdefault(k, []).append(Event(float(t[k]), level, text, agent if agent else None))
    return {k: tuple(v) for k, v in out.items()}
