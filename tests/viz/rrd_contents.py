"""Reading a .rrd back with the Rerun SDK's chunk reader: which entities it holds and what each logged."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
from rerun.chunk import RrdReader

from cfswarm.viz.paths import TIMELINE


@dataclass
class EntityContents:
    """One entity of a recording: its static components and its temporal rows ordered by flight time."""

    static: dict[str, list] = field(default_factory=dict)
    times: list[float] = field(default_factory=list)
    temporal: dict[str, list] = field(default_factory=dict)

    @property
    def rows(self) -> int:
        return len(self.times)

    def values(self, component: str) -> list:
        """Per-row values of a temporal component (e.g. "Points3D:positions"), ordered by flight time."""
        order = np.argsort(np.array(self.times), kind="stable")
        return [self.temporal[component][i] for i in order]

    def sorted_times(self) -> np.ndarray:
        return np.sort(np.array(self.times))


def read_recording(path: str | Path) -> dict[str, EntityContents]:
    """Every entity of the first recording in the file (leading '/' stripped), read through rerun.chunk."""
    entities: dict[str, EntityContents] = {}
    for chunk in RrdReader(path).stream():
        batch: pa.RecordBatch = chunk.to_record_batch()
        contents = entities.setdefault(chunk.entity_path.lstrip("/"), EntityContents())
        data = [name for name in batch.schema.names if ":" in name]
        if chunk.is_static:
            for name in data:
                contents.static[name] = batch.column(name).to_pylist()[-1]
            continue
        times = batch.column(TIMELINE).cast(pa.int64()).to_numpy() / 1e9
        contents.times.extend(times.tolist())
        for name in data:
            contents.temporal.setdefault(name, []).extend(batch.column(name).to_pylist())
    return entities
