"""Replay of flight records: summary, bit-exact re-check of the flocking layer, and rendering.

`check` rebuilds each flock tick's SwarmState and LinkHealth from the record, runs the same
ControlLoop the live runner ran, and compares every reference column bit for bit; the first
difference names the tick, the agent and the column.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from cfswarm.control_loop import ControlLoop
from cfswarm.mission import MissionError
from cfswarm.navigation import SOURCE_SEEKING
from cfswarm.record import ATTITUDE_COLUMNS, RecordError, metadata, read_checked, recorded_mission
from cfswarm.swarm_state import LinkHealth, SwarmState
from cfswarm.verdict import Verdict, judge, trace_from_columns
from cfswarm.viz.flight_view import VizError
from cfswarm.viz.from_record import RecordLayoutError

REFERENCE_COLUMNS = ("ref_x", "ref_y", "ref_z", "ref_vx", "ref_vy", "ref_vz", "ref_ax", "ref_ay", "ref_az")


@dataclass(frozen=True)
class Difference:
    """The first reference that replay could not reproduce."""

    tick: int
    t: float
    agent: int
    column: str
    recorded: float
    recomputed: float

    def __str__(self) -> str:
        return (f"tick {self.tick} (t = {self.t:.3f} s), agent {self.agent}, column {self.column}: "
                f"recorded {self.recorded!r}, recomputed {self.recomputed!r}")


def _tick_arrays(table: pa.Table, n: int) -> dict[str, np.ndarray]:
    """Columns reshaped to (T, N) per tick (rows are written tick by tick, agents in order)."""
    rows = table.num_rows
    if rows % n:
        raise RecordError(f"record has {rows} rows, not a whole number of {n}-agent ticks")
    out = {}
    for name in table.column_names:
        column = table.column(name).to_numpy(zero_copy_only=False)
        out[name] = column.reshape(rows // n, n)
    return out


def check_record(table: pa.Table, source: str) -> tuple[int, Difference | None]:
    """Recompute every flock-phase reference; returns (ticks checked, first difference or None)."""
    meta = metadata(table)
    mission = recorded_mission(meta["mission"], source, meta.get("in_force"))
    n = mission.n_agents
    flock = table.filter(pc.equal(table.column("phase"), "flock"))
    if flock.num_rows == 0:
        return 0, None
    cols = _tick_arrays(flock, n)
    loop = ControlLoop(mission)
    ticks = cols["t"].shape[0]
    for k in range(ticks):
        state = SwarmState(
            float(cols["t"][k, 0]),
            np.column_stack([cols["x"][k], cols["y"][k], cols["z"][k]]),
            np.column_stack([cols["vx"][k], cols["vy"][k], cols["vz"][k]]),
            cols["valid"][k].astype(bool),
            cols["psi"][k].astype(float),
            np.column_stack([cols["true_x"][k], cols["true_y"][k], cols["true_z"][k]]),
            cols["age"][k].astype(float),
            np.column_stack([cols[name][k] for name in ATTITUDE_COLUMNS]).astype(float),
        )
        health = LinkHealth(cols["vbat"][k].astype(float), cols["link_ok"][k].astype(bool),
                            cols["latency_s"][k].astype(float), cols["loss"][k].astype(float))
        if k == 0:
            loop.start(state)
        verdict = loop.step(state, health).verdict
        if verdict.abort is not None:
            break
        refs = verdict.references
        recomputed = np.column_stack([refs.position, refs.velocity, refs.acceleration])  # (N, 9)
        recorded = np.column_stack([cols[name][k] for name in REFERENCE_COLUMNS]).astype(float)
        same = (recomputed == recorded) | (np.isnan(recomputed) & np.isnan(recorded))
        if not same.all():
            agent, column = np.argwhere(~same)[0]
            return k + 1, Difference(k, state.t, int(agent), REFERENCE_COLUMNS[column],
                                     float(recorded[agent, column]), float(recomputed[agent, column]))
    return ticks, None


def record_summary(table: pa.Table, source: str) -> str:
    """What a record says about its flight: phases, duration, per-agent outcome, separation, events."""
    meta = metadata(table)
    mission = recorded_mission(meta["mission"], source, meta.get("in_force"))
    n = mission.n_agents
    cols = _tick_arrays(table, n)
    phases = list(dict.fromkeys(cols["phase"][:, 0].tolist()))
    flocking = cols["phase"][:, 0] == "flock"
    lines = [f"record {source}: mission {mission.name} ({mission.kind}, {n} agents, seed {metadata(table)['seed']})",
             f"  phases: {' -> '.join(phases)}; {cols['t'][-1, 0]:.1f} s of flight, {table.num_rows} rows"]
    if flocking.any():
        last = np.flatnonzero(flocking)[-1]
        position = np.column_stack([cols["x"][last], cols["y"][last], cols["z"][last]])
        velocity = np.column_stack([cols["vx"][last], cols["vy"][last], cols["vz"][last]])
        speed = np.linalg.norm(velocity[:, : mission.dimension], axis=1)
        if mission.kind == SOURCE_SEEKING:
            sources = mission.field.sources()
            k = min(mission.dimension, sources.shape[1])
            distance = np.linalg.norm(position[:, None, :k] - sources[None, :, :k], axis=-1).min(axis=1)
            for i in range(n):
                lines.append(f"  agent {i}: final distance to source {distance[i]:.3f} m, speed {speed[i]:.3f} m/s")
        else:
            for i in range(n):
                lines.append(f"  agent {i}: |Psi - Psi_ref| = {abs(cols['psi'][last, i] - mission.psi_ref):.3f}, "
                             f"speed {speed[i]:.3f} m/s")
        lines.append(f"  minimum separation (measured, flocking) {np.nanmin(cols['min_separation'][flocking, 0]):.3f} m; "
                     f"final lambda_2 {cols['lambda2'][last, 0]:.3f}")
    events = [line for text in cols["event"].ravel() if text for line in text.split("\n")
              if not line.startswith("info:")]
    lines.append(f"  {len(events)} warnings/errors" + (f"; first: {events[0]}" if events else ""))
    lines.append(record_verdict(cols, mission, events).line())
    return "\n".join(lines)


def record_verdict(cols: dict[str, np.ndarray], mission, events: list[str]) -> Verdict:
    """The verdict judged again from the record's columns: the flight completed when it landed without an abort."""
    landed = "done" in set(cols["phase"][:, 0].tolist())
    completed = landed and not any(line.startswith("error: abort:") for line in events)
    return judge(trace_from_columns(cols, mission.dimension), mission.success, mission.kind, mission.field,
                 mission.psi_ref, mission.takeoff_height_m, completed)


def report_check(what: str, difference: str | None) -> int:
    """Print a --check's outcome (what was compared, or where it first differs); 1 when it failed, else 0."""
    if difference is None:
        print(f"check: {what} identical bit for bit")
        return 0
    print(f"check FAILED at {difference}", file=sys.stderr)
    return 1


def replay_command(path: str, check: bool = False, viz: str | None = None) -> int:
    """`cfswarm replay PATH [--check] [--viz ...]`; exit 0, 1 on a difference (--check) or a record that is not
    whole or not what was written (its summary still printed without --check), 2 on an unreadable record or output."""
    try:
        if viz and viz != "live":
            from cfswarm.output_path import check_writable

            check_writable(viz, "--viz", overwrite=True)
        from cfswarm.formation.record import FORMATION_RECORD, record_kind

        if record_kind(path) == FORMATION_RECORD:  # the formation study's records have their own columns
            from cfswarm.formation.replay import formation_replay_command

            return formation_replay_command(path, check, viz)
        table, integrity = read_checked(path)
        meta = metadata(table)  # an unreadable mission or seed is bad input (exit 2) before anything is judged
        recorded_mission(meta["mission"], path, meta.get("in_force"))
        if check and integrity.failed:
            print(f"check FAILED: {path}: {integrity.line()}", file=sys.stderr)
            return 1
        print(record_summary(table, path))
        print(f"  {integrity.line()}")
        status = 1 if integrity.failed else 0
        if check:
            ticks, difference = check_record(table, path)
            status |= report_check(f"{ticks} flock ticks recomputed, every reference", difference)
        if viz:
            from cfswarm.viz.flight_view import render_record

            render_record(table, viz, metadata(table)["mission"])
            print(f"rendered to {viz}")
        return status
    except (RecordError, RecordLayoutError, VizError, MissionError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
