"""Flight records: an Arrow IPC stream (.arrows), one row per (tick, agent), written incrementally.

A batch is flushed at least every second of flight time, so a killed process leaves a record
readable up to its last batch. The schema metadata holds the mission (JSON), the seed and the
package version; `read(path)` returns everything that reached the disk. Each batch carries its
sequence number and the CRC32 of every column, and the stream ends with a footer (ticks, agents,
outcome, the header's CRC), so `read_checked` tells a whole record from a cut or an edited one.
"""

from __future__ import annotations

import dataclasses
import json
import zlib
from abc import ABC, abstractmethod
from pathlib import Path

import numpy as np
import pyarrow as pa

from cfswarm import __version__
from cfswarm.mission import Mission, parse_mission
from cfswarm.tick_record import Tick

VECTOR_COLUMNS = {
    "": ("x", "y", "z"),
    "v": ("vx", "vy", "vz"),
    "ref_": ("ref_x", "ref_y", "ref_z"),
    "ref_v": ("ref_vx", "ref_vy", "ref_vz"),
    "ref_a": ("ref_ax", "ref_ay", "ref_az"),
    "grad_": ("grad_x", "grad_y", "grad_z"),
    "true_grad_": ("true_grad_x", "true_grad_y", "true_grad_z"),
    "true_": ("true_x", "true_y", "true_z"),
    "true_q": ("true_qx", "true_qy", "true_qz", "true_qw"),  # the true attitude's unit quaternion, body to world
}
ATTITUDE_COLUMNS = VECTOR_COLUMNS["true_q"]
# Columns a record written before they were added lacks: read back as NaN, so it still replays.
ADDED_COLUMNS = ATTITUDE_COLUMNS
FLOAT_COLUMNS = [name for names in VECTOR_COLUMNS.values() for name in names] + [
    "psi", "age", "vbat", "latency_s", "loss", "lambda2", "min_separation"]
SCHEMA = pa.schema(
    [("t", pa.float64()), ("agent", pa.int32()), ("phase", pa.string())]
    + [(name, pa.float64()) for name in FLOAT_COLUMNS]
    + [("valid", pa.bool_()), ("link_ok", pa.bool_()), ("event", pa.string())]
)
FORMAT_KEY, FORMAT = "record_format", "2"  # 2: sequence numbers, checksums and a footer; absent before
SEQ_KEY, CRC_KEY, FOOTER_KEY = "seq", "crc32", "footer"  # batch custom metadata
BATCH_KEYS = (SEQ_KEY, CRC_KEY)  # per batch, not merged into the table's metadata by `read`


class RecordError(RuntimeError):
    """A flight record that cannot be read or written."""


class RecordStream(ABC):
    """A new .arrows file: numbered, checksummed batches, then the integrity footer `read` checks.

    The common part of every record kind; a subclass buffers its rows and says in `flush` how they
    become a batch. The file is created exclusively: an existing file is never overwritten unless `overwrite`.
    """

    def __init__(self, path: str | Path, schema: pa.Schema, overwrite: bool = False):
        self.path = Path(path)
        self.schema = schema
        self._sink = open(self.path, "wb" if overwrite else "xb")  # closed by close() or discard()
        options = pa.ipc.IpcWriteOptions(compression="zstd")  # about 4x smaller; read back transparently
        self._writer = pa.ipc.new_stream(self._sink, self.schema, options=options)
        self.rows = 0
        self._batches = 0
        self._ticks = 0
        self._agents: int | None = None
        self._t_end: float | None = None
        self._phase: str | None = None

    @abstractmethod
    def flush(self) -> None:
        """Write the buffered rows as one batch (each record kind buffers its own)."""

    def _count(self, t: float, phase: str, agents: int) -> None:
        """One more tick of `agents` rows buffered, at flight time t in phase."""
        self._ticks += 1
        self._agents, self._t_end, self._phase = agents, t, phase

    def _write(self, batch: pa.RecordBatch, custom: dict[str, str]) -> None:
        self._writer.write_batch(batch, custom_metadata=signed(batch, self._batches, custom))
        self._sink.flush()
        self.rows += batch.num_rows
        self._batches += 1

    def _close_with(self, outcome: str, closing: dict[str, str]) -> None:
        """Flush, then end the stream with the footer (ticks, agents, outcome) and the closing metadata."""
        if self._writer is None:
            return
        try:
            self.flush()
            footer = {"ticks": self._ticks, "agents": self._agents, "rows": self.rows, "batches": self._batches,
                      "t_end": self._t_end, "outcome": outcome, "header_crc32": header_crc(self.schema)}
            self._write(pa.RecordBatch.from_pylist([], schema=self.schema),
                        {**closing, FOOTER_KEY: json.dumps(footer, sort_keys=True)})
            self._writer.close()
        finally:
            self._sink.close()
            self._writer = None

    def discard(self) -> None:
        """Close and delete a record of a flight that never started (the file was created by this recorder)."""
        if self._writer is not None:
            self._writer = None
            self._sink.close()
        self.path.unlink(missing_ok=True)


class Recorder(RecordStream):
    """Appends flocking ticks to a record and flushes a batch every `flush_every_s` of flight time."""

    def __init__(self, path: str | Path, mission_raw: dict, seed: int, extra: dict[str, str] | None = None,
                 flush_every_s: float = 1.0, overwrite: bool = False):
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        in_force = recorded_mission(mission_raw, str(path)).in_force()
        metadata = {"mission": json.dumps(mission_raw, sort_keys=True), "seed": str(seed), "cfswarm_version": __version__,
                    "in_force": json.dumps(in_force, sort_keys=True), FORMAT_KEY: FORMAT}
        metadata.update(extra or {})
        super().__init__(path, SCHEMA.with_metadata(metadata), overwrite)
        self._pending: list[Tick] = []
        self._closing_metadata: dict[str, str] = {}
        self._last_flush_t: float | None = None
        self.flush_every_s = flush_every_s
        self._abort: str | None = None

    def append(self, tick: Tick) -> None:
        """Buffer one tick (N rows); flush when a second of flight time has gathered."""
        self._pending.append(_without_adjacency(tick))
        self._count(tick.t, tick.phase, tick.state.n_agents)
        if self._abort is None:
            self._abort = next((event.text[len("abort: "):] for event in tick.events
                                if event.level == "error" and event.text.startswith("abort: ")), None)
        if self._last_flush_t is None:
            self._last_flush_t = tick.t
        if tick.t - self._last_flush_t >= self.flush_every_s:
            self.flush()
            self._last_flush_t = tick.t

    def annotate(self, values: dict[str, str]) -> None:
        """Metadata known only at the end (the verdict): written with the footer, read back by `read`."""
        self._closing_metadata.update(values)

    def flush(self) -> None:
        """Write the buffered ticks as one numbered, checksummed batch."""
        if not self._pending:
            return
        self._write(pa.RecordBatch.from_pydict(ticks_columns(self._pending), schema=self.schema), {})
        self._pending.clear()

    def outcome(self) -> str:
        """How the recorded flight ended, from its ticks: completed, aborted (with the reason), or cut short."""
        if self._abort is not None:
            return f"aborted: {self._abort}"
        return "completed" if self._phase == "done" else f"ended in phase {self._phase or 'none'} without landing"

    def close(self) -> None:
        """Flush, then end the stream with the footer and the closing metadata."""
        self._close_with(self.outcome(), self._closing_metadata)


def column_crcs(batch: pa.RecordBatch) -> list[int]:
    """CRC32 of each column's values (nulls, numbers, booleans, string offsets and bytes), in schema order.

    Computed from the values, not from the file's buffers, so compression and padding do not matter and
    the same values always give the same checksum.
    """
    out = []
    for column in batch.columns:
        crc = zlib.crc32(np.asarray(column.is_null()).tobytes()) if column.null_count else 0
        if pa.types.is_string(column.type) or pa.types.is_binary(column.type):
            buffers = column.buffers()
            offsets = np.frombuffer(buffers[1], dtype=np.int32)[column.offset: column.offset + len(column) + 1]
            if offsets.size:
                crc = zlib.crc32((offsets - offsets[0]).tobytes(), crc)
                crc = zlib.crc32(memoryview(buffers[2])[offsets[0]: offsets[-1]] if buffers[2] else b"", crc)
        else:  # nulls (hashed above) filled, so every value is a number or a boolean
            filled = column.fill_null(False if pa.types.is_boolean(column.type) else 0) if column.null_count else column
            crc = zlib.crc32(np.ascontiguousarray(filled.to_numpy(zero_copy_only=False)).tobytes(), crc)
        out.append(crc)
    return out


def metadata_crc(num_rows: int, custom: dict[str, str]) -> int:
    """CRC32 of a batch's row count and custom metadata (its sequence number, the footer), the checksum aside."""
    text = json.dumps([num_rows, sorted((k, v) for k, v in custom.items() if k != CRC_KEY)])
    return zlib.crc32(text.encode())


def signed(batch: pa.RecordBatch, seq: int, custom: dict[str, str]) -> dict[str, str]:
    """The custom metadata of batch number `seq`: its sequence number and checksums, plus `custom`."""
    out = {**custom, SEQ_KEY: str(seq)}
    crcs = column_crcs(batch) + [metadata_crc(batch.num_rows, out)]
    out[CRC_KEY] = ",".join(f"{crc:08x}" for crc in crcs)
    return out


def header_crc(schema: pa.Schema) -> str:
    """CRC32 of the record's header: its columns and types and its metadata (mission, seed, version)."""
    fields = [(field.name, str(field.type)) for field in schema]
    meta = sorted((k.decode(errors="replace"), v.decode(errors="replace")) for k, v in (schema.metadata or {}).items())
    return f"{zlib.crc32(json.dumps([fields, meta]).encode()):08x}"


def _without_adjacency(tick: Tick) -> Tick:
    """The tick as buffered until the next flush: the record has no use for the (N, N) adjacency the live view draws."""
    return tick if tick.adjacency is None else dataclasses.replace(tick, adjacency=None)


def ticks_columns(ticks: list[Tick]) -> dict[str, np.ndarray]:
    """The rows of consecutive ticks (N agents each) as column arrays of the record's schema, built in one pass."""
    n = ticks[0].state.n_agents
    nan_rows = np.full(n, np.nan)
    nan3 = np.full((n, 3), np.nan)
    nan4 = np.full((n, 4), np.nan)

    def stacked(values: list[np.ndarray | None], missing: np.ndarray) -> np.ndarray:
        return np.concatenate([missing if value is None else value for value in values])

    states = [tick.state for tick in ticks]
    refs = [tick.references for tick in ticks]
    health = [tick.health for tick in ticks]
    vectors = {
        "": stacked([state.positions for state in states], nan3),
        "v": stacked([state.velocities for state in states], nan3),
        "ref_": stacked([ref.position for ref in refs], nan3),
        "ref_v": stacked([ref.velocity for ref in refs], nan3),
        "ref_a": stacked([ref.acceleration for ref in refs], nan3),
        "grad_": stacked([tick.gradient for tick in ticks], nan3),
        "true_grad_": stacked([tick.true_gradient for tick in ticks], nan3),
        "true_": stacked([state.true_positions for state in states], nan3),
        "true_q": stacked([state.true_attitudes for state in states], nan4),
    }
    columns: dict[str, np.ndarray] = {
        "t": np.repeat([tick.t for tick in ticks], n),
        "agent": np.tile(np.arange(n, dtype=np.int32), len(ticks)),
        "phase": np.repeat(np.array([tick.phase for tick in ticks], dtype=object), n),
    }
    for prefix, names in VECTOR_COLUMNS.items():
        for axis, name in enumerate(names):
            columns[name] = np.ascontiguousarray(vectors[prefix][:, axis], dtype=float)
    columns["psi"] = stacked([state.psi for state in states], nan_rows)
    columns["age"] = stacked([state.age for state in states], np.zeros(n))
    columns["vbat"] = stacked([None if h is None else h.battery_v for h in health], nan_rows)
    columns["latency_s"] = stacked([None if h is None or not h.latency_p95_s.size else h.latency_p95_s for h in health], nan_rows)
    columns["loss"] = stacked([None if h is None or not h.packet_loss.size else h.packet_loss for h in health], nan_rows)
    columns["lambda2"] = np.repeat([tick.lambda2 for tick in ticks], n)
    columns["min_separation"] = np.repeat([tick.min_separation for tick in ticks], n)
    columns["valid"] = np.concatenate([state.valid for state in states]).astype(bool)
    columns["link_ok"] = stacked([None if h is None else h.link_ok for h in health], np.ones(n, dtype=bool)).astype(bool)
    events = np.full(n * len(ticks), "", dtype=object)
    for k, tick in enumerate(ticks):
        for event in tick.events:
            row = k * n + (event.agent if event.agent is not None and 0 <= event.agent < n else 0)
            line = f"{event.level}: {event.text}"
            events[row] = f"{events[row]}\n{line}" if events[row] else line
    columns["event"] = events
    return columns


@dataclasses.dataclass(frozen=True)
class Integrity:
    """Whether a record is what was written: verified, unverifiable (an older format) or failed (with where)."""

    status: str  # "verified", "unverifiable" or "failed"
    detail: str

    @property
    def failed(self) -> bool:
        return self.status == "failed"

    def line(self) -> str:
        return f"integrity: {self.status} ({self.detail})" if self.status != "failed" else f"integrity FAILED: {self.detail}"


@dataclasses.dataclass
class _Stream:
    """What a pass over a record's stream found: its header, its whole batches and why it stopped."""

    schema: pa.Schema
    batches: list[pa.RecordBatch]
    customs: list[dict[str, str]]
    stopped: str | None  # None at a clean end of stream, else why the next batch could not be read


def read(path: str | Path) -> pa.Table:
    """Every complete batch of a flight record (a record cut short by a killed process reads up to its last batch)."""
    return _table(_scan(Path(path)), SCHEMA)


def read_checked(path: str | Path, schema: pa.Schema = SCHEMA) -> tuple[pa.Table, Integrity]:
    """The record as `read` gives it and whether it is whole and unaltered (see `Integrity`); `schema` the columns
    a record of another kind has (cfswarm.formation's)."""
    stream = _scan(Path(path), schema)
    return _table(stream, schema), _integrity(stream)


def _scan(path: Path, expected: pa.Schema = SCHEMA) -> _Stream:
    if "\0" in str(path):
        raise RecordError(f"{str(path)!r}: a path with a NUL character is no flight record")
    try:
        if not path.exists():
            raise RecordError(f"{path}: no such flight record")
        if not path.is_file():
            raise RecordError(f"{path}: not a regular file (a directory or a device); give the path of a .arrows record")
    except OSError as exc:
        raise RecordError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    batches, customs = [], []
    try:
        reader = pa.ipc.open_stream(pa.memory_map(str(path), "r"))
    except (pa.ArrowException, OSError, MemoryError) as exc:
        raise RecordError(f"{path}: not a cfswarm flight record (Arrow IPC stream): {exc}") from None
    _check_schema(reader.schema, path, expected)
    stopped = None
    while True:
        try:
            batch, custom = reader.read_next_batch_with_custom_metadata()
            batch.validate(full=True)  # offsets and lengths in bounds before any value is looked at
        except StopIteration:
            break
        except (pa.ArrowException, OSError, MemoryError, ValueError) as exc:
            stopped = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
            break
        batches.append(batch)
        customs.append({k.decode(errors="replace"): v.decode(errors="replace") for k, v in (custom or {}).items()})
    return _Stream(reader.schema, batches, customs, stopped)


def _check_schema(schema: pa.Schema, path: Path, expected: pa.Schema = SCHEMA) -> None:
    """Every column of the record's contract is there once, with its type, and no other; the added columns may
    all be absent (a record written before them), never some of them."""
    unknown = [name for name in schema.names if expected.get_field_index(name) < 0]
    if unknown:
        raise RecordError(f"{path}: column {unknown[0][:40]}: not a column of a cfswarm flight record")
    older = not any(name in schema.names for name in ADDED_COLUMNS)
    for field in expected:
        found = schema.get_all_field_indices(field.name)
        if not found and older and field.name in ADDED_COLUMNS:
            continue
        if not found:
            raise RecordError(f"{path}: column {field.name}: missing (not a whole cfswarm flight record)")
        if len(found) > 1:
            raise RecordError(f"{path}: column {field.name}: given {len(found)} times")
        kind = schema.field(found[0]).type
        if kind != field.type:
            raise RecordError(f"{path}: column {field.name}: is {kind}, expected {field.type}")


def _table(stream: _Stream, expected: pa.Schema) -> pa.Table:
    """The stream's batches as one table with its closing metadata; an added column it lacks filled with NaN."""
    closing = {k: v for custom in stream.customs for k, v in custom.items() if k not in BATCH_KEYS}
    table = pa.Table.from_batches(stream.batches, schema=stream.schema)
    for name in ADDED_COLUMNS:
        if expected.get_field_index(name) >= 0 and name not in table.column_names:
            table = table.append_column(pa.field(name, pa.float64()), pa.array(np.full(table.num_rows, np.nan)))
    return table.replace_schema_metadata({**(stream.schema.metadata or {}), **closing}) if closing else table


def _times(batch: pa.RecordBatch) -> np.ndarray:
    """The batch's t column (a null, in an edited record, as NaN)."""
    return batch.column(batch.schema.get_field_index("t")).to_numpy(zero_copy_only=False).astype(float)


def _span(batch: pa.RecordBatch) -> str:
    t = _times(batch)
    return f"t = {t[0]:.2f}-{t[-1]:.2f} s" if t.size else "no rows"


def _integrity(stream: _Stream) -> Integrity:
    """Check sequence numbers, checksums and the footer of a record written with them."""
    meta = stream.schema.metadata or {}
    if meta.get(FORMAT_KEY.encode()) != FORMAT.encode():
        return Integrity("unverifiable", "written before integrity checks")

    def failed(detail: str) -> Integrity:
        return Integrity("failed", detail)

    footer, ticks_rows, t_end = None, 0, None
    for k, (batch, custom) in enumerate(zip(stream.batches, stream.customs)):
        where = f"batch {k} ({_span(batch)})"
        if footer is not None:
            return failed(f"{where} follows the footer")
        seq = custom.get(SEQ_KEY)
        if seq is None or not (seq.isascii() and seq.isdigit() and len(seq) <= 18):
            return failed(f"{where} has no sequence number")
        if int(seq) != k:
            return failed(f"sequence gap at {where}: numbered {int(seq)}, expected {k}"
                          + (f" ({int(seq) - k} missing)" if int(seq) > k else ""))
        crcs = custom.get(CRC_KEY, "").split(",")
        if len(crcs) != batch.num_columns + 1:
            return failed(f"{where} has no checksum of every column")
        for name, stored, computed in zip([*batch.schema.names, "metadata"], crcs,
                                          [*column_crcs(batch), metadata_crc(batch.num_rows, custom)]):
            if stored != f"{computed:08x}":
                return failed(f"checksum mismatch in column {name} of {where}" if name != "metadata"
                              else f"checksum mismatch in the row count or metadata of {where}")
        if FOOTER_KEY in custom:
            footer = custom[FOOTER_KEY]
        else:
            ticks_rows += batch.num_rows
            if batch.num_rows:
                t_end = _times(batch)[-1]
    cut = f"truncated at t = {t_end:.2f} s" if t_end is not None else "truncated before its first tick"
    if stream.stopped is not None and footer is None:
        return failed(f"{cut}: batch {len(stream.batches)} is unreadable ({stream.stopped})")
    if footer is None:
        return failed(f"{cut}: the stream ends after batch {len(stream.batches) - 1} without its footer "
                      "(the recording process did not close it)")
    if stream.stopped is not None:
        return failed(f"unreadable data after the footer ({stream.stopped})")
    try:
        summary = json.loads(footer)
        ticks, agents, batches = int(summary["ticks"]), int(summary["agents"] or 0), int(summary["batches"])
        outcome, written_header = str(summary["outcome"]), summary["header_crc32"]
    except (ValueError, TypeError, KeyError, RecursionError, OverflowError):
        return failed("the footer is not a table of ticks, agents, batches, outcome and header checksum")
    if written_header != header_crc(stream.schema):
        return failed("the header (columns, mission, seed or version) differs from what was written")
    if batches != len(stream.batches) - 1:
        return failed(f"the footer says {batches} batches, the record holds {len(stream.batches) - 1}")
    if ticks_rows != ticks * agents:
        held = f"{ticks_rows // agents} ticks" if agents and ticks_rows % agents == 0 else f"{ticks_rows} rows"
        return failed(f"the footer says {ticks} ticks of {agents} agents, the record holds {held}")
    return Integrity("verified", f"{len(stream.batches) - 1} batches, {ticks} ticks of {agents} agents, {outcome}")


def metadata(table: pa.Table) -> dict[str, object]:
    """The record's metadata: mission (dict), seed (int), cfswarm_version, in_force (dict) and any extra keys.

    A record may have been edited: metadata that is not text, not JSON, nested past reason or of the
    wrong kind is a RecordError, never a traceback.
    """
    try:
        raw = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    except UnicodeDecodeError:
        raise RecordError("flight record's metadata is not text") from None
    if "mission" not in raw:
        raise RecordError("flight record has no mission in its metadata")
    out: dict[str, object] = dict(raw)
    for key in ("mission", "in_force"):
        if key in raw:
            out[key] = _json_table(raw[key], key)
    try:
        out["seed"] = int(raw.get("seed", "0"))
    except ValueError:
        raise RecordError(f"flight record's seed {raw['seed'][:40]!r} is not an integer") from None
    return out


def _json_table(text: str, key: str) -> dict:
    """One JSON table of the record's metadata."""
    try:
        value = json.loads(text)
    except (json.JSONDecodeError, RecursionError):
        raise RecordError(f"flight record's {key} metadata is not JSON") from None
    if not isinstance(value, dict):
        raise RecordError(f"flight record's {key} metadata is not a table of values")
    return value


IN_FORCE_MISSION_KEYS = ("navigation", "gradient", "hessian")
IN_FORCE_FLOCKING_KEYS = ("d", "r", "epsilon", "h", "a", "b", "c", "c1", "c2", "mu", "beta", "comm_range", "memory_s",
                          "coupling")


def recorded_mission(raw: dict, source: str, in_force: dict | None = None) -> Mission:
    """The mission a record flew (its metadata's JSON), validated again; its firmware files are not needed.

    The param and anchor paths of the flight may not exist where the record is replayed, and
    nothing replay recomputes depends on them, so the defaults stand in. The flocking values the
    record states in force (`in_force`) replace any default, so a record replays as it flew after
    a later version changed the defaults.
    """
    raw = {key: dict(value) if isinstance(value, dict) else value for key, value in raw.items()}
    raw.pop("firmware", None)
    if in_force:
        mission = raw.setdefault("mission", {})
        flocking = raw.setdefault("flocking", {})
        mission.update({key: in_force[key] for key in IN_FORCE_MISSION_KEYS if key in in_force})
        flocking.update({key: in_force[key] for key in IN_FORCE_FLOCKING_KEYS if key in in_force})
    return parse_mission(raw, f"{source} (recorded mission)", Path(source).stem, None)
