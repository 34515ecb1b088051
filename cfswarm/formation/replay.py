"""Replay of formation records: summary, bit-exact check by flying the recorded mission and seed again, rendering.

The network has controller and filter states the record does not hold, so `--check` re-flies the
whole recorded mission from its seed (the flight is deterministic) and compares every recorded
column bit for bit; the first difference names the sample, the agent and the column.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cfswarm.formation.flight import fly_formation, trace_from_columns
from cfswarm.formation.mission_file import FormationMission, parse_formation_mission
from cfswarm.formation.record import FLOAT_COLUMNS, FORMATION_SCHEMA, sample_arrays
from cfswarm.formation.verdict import judge, summary_lines
from cfswarm.mission import MissionError
from cfswarm.record import RecordError, metadata, read_checked
from cfswarm.replay import report_check


def recorded_formation(meta: dict, source: str) -> FormationMission:
    """The mission a formation record flew, validated again, with the record's seed."""
    mission = parse_formation_mission(meta["mission"], f"{source} (recorded mission)", Path(source).stem)
    return mission.with_overrides(seed=int(meta["seed"]))


def check_formation(cols: dict[str, np.ndarray], mission: FormationMission) -> tuple[int, str | None]:
    """Fly the mission again and compare every recorded sample; (samples compared, the first difference or None)."""
    flown: list[dict[str, np.ndarray]] = []
    fly_formation(mission, lambda t, phase, row: flown.append({"t": np.full(row["x"].shape, t), **row}))
    samples = cols["t"].shape[0]
    if samples > len(flown) or cols["t"].shape[1] != mission.n_agents:
        return 0, f"the record holds {samples} samples of {cols['t'].shape[1]} agents, the mission flies {len(flown)} of {mission.n_agents}"
    for name in ("t", *FLOAT_COLUMNS):
        again = np.stack([row[name] for row in flown[:samples]])
        recorded = cols[name].astype(float)
        same = (again == recorded) | (np.isnan(again) & np.isnan(recorded))
        if not same.all():
            k, agent = np.argwhere(~same)[0]
            return int(k) + 1, (f"sample {k} (t = {cols['t'][k, 0]:.2f} s), agent {agent}, column {name}: "
                                f"recorded {recorded[k, agent]!r}, flown again {again[k, agent]!r}")
    return samples, None


def formation_replay_command(path: str, check: bool, viz: str | None) -> int:
    """`cfswarm replay RECORD [--check] [--viz]` for a formation record; exit 0, 1 on a difference or a damaged record, 2 bad input."""
    try:
        table, integrity = read_checked(path, FORMATION_SCHEMA)
        meta = metadata(table)
        mission = recorded_formation(meta, path)
        if check and integrity.failed:
            print(f"check FAILED: {path}: {integrity.line()}", file=sys.stderr)
            return 1
        cols = sample_arrays(table, mission.n_agents)
        if cols["t"].shape[0] == 0:
            raise RecordError(f"{path}: the record holds no sample")
        trace = trace_from_columns(cols["t"][:, 0].astype(float), cols["phase"][:, 0], cols, mission)
        print(f"record {path}: formation mission {mission.name} ({mission.n_agents} agents, seed {mission.seed})")
        outcome = judge(trace, mission.success, mission.offsets)
        print("\n".join(summary_lines(mission.name, mission.design, mission.seed, outcome)[1:]))
        print(f"  {integrity.line()}")
        status = 1 if integrity.failed else 0
        if check:
            samples, difference = check_formation(cols, mission)
            status |= report_check(f"{samples} samples flown again from the recorded mission and seed, every column",
                                   difference)
        if viz:
            from cfswarm.formation.cli import open_viz

            view = open_viz(viz, mission)
            try:
                for k in range(cols["t"].shape[0]):  # samples in time order, as they were flown
                    row = {name: cols[name][k].astype(float) for name in FLOAT_COLUMNS}
                    view.log_sample(float(cols["t"][k, 0]), row, trace.avoiding[k])
            finally:
                view.close()
            print(f"rendered to {viz}")
        return status
    except (RecordError, MissionError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
