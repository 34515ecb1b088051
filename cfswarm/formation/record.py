"""Formation flight records: the flight record's Arrow stream, checksums and footer (cfswarm.record) with the study's columns.

One row per (recorded sample, agent): the handle point, heading, body velocities, the reference the
agent tracks, its inputs, the obstacle repulsion, its formation error (Figure 4.9, per agent), its
clearance to the obstacles and the leader's path point. The metadata's record_kind tells replay
which columns to expect.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa

from cfswarm import __version__
from cfswarm.record import FORMAT, FORMAT_KEY, RecordError, RecordStream

RECORD_KIND_KEY, FORMATION_RECORD = "record_kind", "formation"
FLOAT_COLUMNS = ("x", "y", "heading", "v_n", "v_t", "ref_x", "ref_y", "u_f", "u_tau", "repulsion_x", "repulsion_y",
                 "formation_error_x", "formation_error_y", "formation_error", "clearance", "path_x", "path_y")
FORMATION_SCHEMA = pa.schema([("t", pa.float64()), ("agent", pa.int32()), ("phase", pa.string())]
                             + [(name, pa.float64()) for name in FLOAT_COLUMNS])


class FormationRecorder(RecordStream):
    """Appends samples (N rows each) to a new .arrows file, a batch every `batch_samples` samples (a second of flight
    at 10 samples a second, as flight records flush), so a killed process leaves its record readable; `close` writes
    the footer."""

    def __init__(self, path: str | Path, mission_raw: dict, seed: int, overwrite: bool = False, batch_samples: int = 10):
        metadata = {"mission": json.dumps(mission_raw, sort_keys=True), "seed": str(seed),
                    "cfswarm_version": __version__, FORMAT_KEY: FORMAT, RECORD_KIND_KEY: FORMATION_RECORD}
        super().__init__(path, FORMATION_SCHEMA.with_metadata(metadata), overwrite)
        self._pending: list[dict[str, np.ndarray]] = []
        self.batch_samples = batch_samples

    def append(self, t: float, phase: str, columns: dict[str, np.ndarray]) -> None:
        """Buffer one sample: the float columns over agents (N,) each."""
        n = columns["x"].shape[0]
        self._pending.append({"t": np.full(n, t), "agent": np.arange(n, dtype=np.int32),
                              "phase": np.full(n, phase, dtype=object), **columns})
        self._count(t, phase, n)
        if len(self._pending) >= self.batch_samples:
            self.flush()

    def flush(self) -> None:
        if not self._pending:
            return
        joined = {name: np.concatenate([sample[name] for sample in self._pending]) for name in FORMATION_SCHEMA.names}
        self._write(pa.RecordBatch.from_pydict(joined, schema=self.schema), {})
        self._pending.clear()

    def close(self, outcome: str | None = None) -> None:
        """Flush and end the stream with the footer the integrity check of cfswarm.record reads."""
        self._close_with(outcome or f"ended in phase {self._phase or 'none'}", {})


def record_kind(path: str | Path) -> str:
    """The kind a record's header declares ('formation', or 'flocking' when it declares none); '' if it is no Arrow stream."""
    try:
        with pa.memory_map(str(path), "r") as source:
            metadata = pa.ipc.open_stream(source).schema.metadata or {}
    except (pa.ArrowException, OSError, ValueError, MemoryError):
        return ""  # cfswarm.record says what is wrong with it
    return metadata.get(RECORD_KIND_KEY.encode(), b"flocking").decode(errors="replace")


def sample_arrays(table: pa.Table, n: int) -> dict[str, np.ndarray]:
    """The record's columns as (samples, N) arrays (rows are written sample by sample, agents in order)."""
    if n <= 0 or table.num_rows % n:
        raise RecordError(f"record has {table.num_rows} rows, not a whole number of {n}-agent samples")
    return {name: table.column(name).to_numpy(zero_copy_only=False).reshape(-1, n) for name in table.column_names}
