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
from cfswarm.record import FOOTER_KEY, FORMAT, FORMAT_KEY, RecordError, header_crc, signed

RECORD_KIND_KEY, FORMATION_RECORD = "record_kind", "formation"
FLOAT_COLUMNS = ("x", "y", "heading", "v_n", "v_t", "ref_x", "ref_y", "u_f", "u_tau", "repulsion_x", "repulsion_y",
                 "formation_error_x", "formation_error_y", "formation_error", "clearance", "path_x", "path_y")
FORMATION_SCHEMA = pa.schema([("t", pa.float64()), ("agent", pa.int32()), ("phase", pa.string())]
                             + [(name, pa.float64()) for name in FLOAT_COLUMNS])


class FormationRecorder:
    """Appends samples (N rows each) to a new .arrows file, a batch every `batch_samples` samples (a second of flight
    at 10 samples a second, as flight records flush), so a killed process leaves its record readable; `close` writes
    the footer."""

    def __init__(self, path: str | Path, mission_raw: dict, seed: int, overwrite: bool = False, batch_samples: int = 10):
        self.path = Path(path)
        metadata = {"mission": json.dumps(mission_raw, sort_keys=True), "seed": str(seed),
                    "cfswarm_version": __version__, FORMAT_KEY: FORMAT, RECORD_KIND_KEY: FORMATION_RECORD}
        self.schema = FORMATION_SCHEMA.with_metadata(metadata)
        self._sink = open(self.path, "wb" if overwrite else "xb")
        self._writer = pa.ipc.new_stream(self._sink, self.schema, options=pa.ipc.IpcWriteOptions(compression="zstd"))
        self._pending: list[dict[str, np.ndarray]] = []
        self.batch_samples = batch_samples
        self._batches = self._ticks = self.rows = 0
        self._agents: int | None = None
        self._t_end: float | None = None
        self._phase = "none"

    def append(self, t: float, phase: str, columns: dict[str, np.ndarray]) -> None:
        """Buffer one sample: the float columns over agents (N,) each."""
        n = columns["x"].shape[0]
        self._pending.append({"t": np.full(n, t), "agent": np.arange(n, dtype=np.int32),
                              "phase": np.full(n, phase, dtype=object), **columns})
        self._ticks += 1
        self._agents, self._t_end, self._phase = n, t, phase
        if len(self._pending) >= self.batch_samples:
            self.flush()

    def flush(self) -> None:
        if not self._pending:
            return
        joined = {name: np.concatenate([sample[name] for sample in self._pending]) for name in FORMATION_SCHEMA.names}
        self._write(pa.RecordBatch.from_pydict(joined, schema=self.schema), {})
        self._pending.clear()

    def _write(self, batch: pa.RecordBatch, custom: dict[str, str]) -> None:
        self._writer.write_batch(batch, custom_metadata=signed(batch, self._batches, custom))
        self._sink.flush()
        self.rows += batch.num_rows
        self._batches += 1

    def close(self, outcome: str | None = None) -> None:
        """Flush and end the stream with the footer the integrity check of cfswarm.record reads."""
        if self._writer is None:
            return
        try:
            self.flush()
            footer = {"ticks": self._ticks, "agents": self._agents, "rows": self.rows, "batches": self._batches,
                      "t_end": self._t_end, "outcome": outcome or f"ended in phase {self._phase}",
                      "header_crc32": header_crc(self.schema)}
            self._write(pa.RecordBatch.from_pylist([], schema=self.schema), {FOOTER_KEY: json.dumps(footer, sort_keys=True)})
            self._writer.close()
        finally:
            self._sink.close()
            self._writer = None

    def discard(self) -> None:
        """Close and delete the file of a flight that never started."""
        if self._writer is not None:
            self._writer = None
            self._sink.close()
        self.path.unlink(missing_ok=True)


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
