"""The TOC registry: every log variable and parameter the emulated firmware exposes, with ids, types and CRC.

Both tables of contents live here so a reader finds every name in one place. The log TOC
maps each firmware name to the simulated swarm's array that feeds it, scaled to the unit
and stored type the firmware uses; the param TOC is built from the simulated drone's
ParamStore specs (sim/params.py, data from firmware_params/).
"""

from __future__ import annotations

import math
import struct
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from firmware_params import load_crazyflie_constants
from firmware_params.firmware_toc import load_firmware_toc

TOC_NAME_LIMIT = 24  # len(group) + len(name): a TOC item reply must fit in 30 bytes

# Log type codes (log.h) -> (struct format, numpy dtype)
LOG_TYPES: dict[int, tuple[str, str]] = {
    1: ("B", "u1"),
    2: ("H", "<u2"),
    3: ("I", "<u4"),
    4: ("b", "i1"),
    5: ("h", "<i2"),
    6: ("i", "<i4"),
    7: ("f", "<f4"),
    8: ("e", "<f2"),
}
LOG_UINT8, LOG_UINT16, LOG_UINT32, LOG_INT8, LOG_INT16, LOG_INT32, LOG_FLOAT, LOG_FP16 = range(1, 9)
LOG_GROUP_START = 0x81  # LOG_GROUP | LOG_START, only hashed into the CRC
LOG_GROUP_STOP = 0x80

# Param type codes (param.h, low nibble) -> struct format
PARAM_TYPES: dict[int, str] = {
    0x08: "B", 0x09: "H", 0x0A: "I", 0x0B: "Q",
    0x00: "b", 0x01: "h", 0x02: "i", 0x03: "q",
    0x05: "e", 0x06: "f", 0x07: "d",
}
PARAM_GROUP_START = 0x81
PARAM_GROUP_STOP = 0x80
EXTENDED_PERSISTENT = 0x01
PARAM_CORE = 0x20  # param.h PARAM_CORE: kept in the TOC type byte, ignored by cflib

STANDARD_GRAVITY = load_crazyflie_constants().gravity_mps2  # m/s^2 per g, as the firmware logs accelerations
MILLI = 1000.0

TOC_ITEM = 0x02  # TOC command byte "get item" (v2, u16 id)


class TocError(ValueError):
    """A name or type that the firmware could not have in its TOC (too long, unknown type code)."""


def _range_of(fmt: str) -> tuple[float, float]:
    """Representable range of a struct format: integer limits, +-65504 for fp16, unbounded for float/double."""
    if fmt == "e":
        return -65504.0, 65504.0
    if fmt in "fd":
        return -np.inf, np.inf
    bits = struct.calcsize(fmt) * 8
    if fmt.isupper():
        return 0.0, float(2**bits - 1)
    return float(-(2 ** (bits - 1))), float(2 ** (bits - 1) - 1)


@dataclass(frozen=True)
class Conversion:
    """How values become k columns of given struct formats: integer columns truncate, every column saturates."""

    low: np.ndarray  # (k,)
    high: np.ndarray  # (k,)
    integer: np.ndarray  # (k,) bool

    @classmethod
    def of(cls, formats: Sequence[str]) -> "Conversion":
        limits = np.array([_range_of(f) for f in formats], dtype=float).reshape(-1, 2)
        return cls(limits[:, 0], limits[:, 1], np.array([f not in "efd" for f in formats], dtype=bool))

    def apply(self, values: np.ndarray) -> np.ndarray:
        """(N, k) values cast as the firmware's C casts do; non-finite values become 0 in integer columns."""
        values = np.asarray(values, dtype=float)
        integral = np.trunc(np.where(np.isfinite(values), values, 0.0))
        return np.clip(np.where(self.integer, integral, values), self.low, self.high)


def _check_name(group: str, name: str) -> None:
    if len(group) + len(name) > TOC_NAME_LIMIT or not group or not name:
        raise TocError(f"TOC name {group}.{name} is longer than the firmware's {TOC_NAME_LIMIT} characters")


def toc_crc(entries: Sequence[tuple[int, str]]) -> int:
    """Chained CRC-32 over (previous crc LE, type byte, name) per entry, group markers included (log.c/param_logic.c).

    It depends on names and types only, never on values, so cflib's cache key is stable across writes.
    """
    crc = 0
    for type_byte, name in entries:
        crc = zlib.crc32(struct.pack("<I", crc) + bytes((type_byte,)) + name.encode("ascii"))
    return crc


def _grouped_crc(items: Sequence[tuple[str, str, int]], start: int, stop: int) -> int:
    """CRC of (group, name, type) items with start/stop markers around each run of one group."""
    entries: list[tuple[int, str]] = []
    current = None
    for group, name, type_byte in items:
        if group != current:
            if current is not None:
                entries.append((stop, ""))
            entries.append((start, group))
            current = group
        entries.append((type_byte, name))
    if current is not None:
        entries.append((stop, ""))
    return toc_crc(entries)


def toc_item_reply(ident: int, type_byte: int, group: str, name: str) -> bytes:
    """TOC item payload `02 id_lo id_hi type group\\0 name\\0`, no padding after the last NUL (cflib drops the last byte)."""
    return struct.pack("<BHB", TOC_ITEM, ident, type_byte) + group.encode("ascii") + b"\0" + name.encode("ascii") + b"\0"


# ---------------------------------------------------------------- log TOC


def compress_quaternions(quaternions_xyzw: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions [x, y, z, w] -> (N,) uint32 in the firmware's quatcompress.h format.

    Bits 31..30 hold the index of the largest component; the other three follow MSB first in
    ascending index, each a sign bit (relative to the largest) and a 9-bit magnitude.
    """
    q = np.asarray(quaternions_xyzw, dtype=float)
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    usable = np.isfinite(norm) & (norm > 0)
    q = np.where(usable, q / np.where(usable, norm, 1.0), [0.0, 0.0, 0.0, 1.0])  # a broken estimate logs as level
    largest = np.argmax(np.abs(q), axis=1)
    largest_negative = q[np.arange(q.shape[0]), largest] < 0
    packed = largest.astype(np.uint64)
    for index in range(4):
        others = largest != index
        negative = (q[:, index] < 0) ^ largest_negative
        magnitude = np.rint(511.0 * np.abs(q[:, index]) * np.sqrt(2.0)).astype(np.uint64)
        field = (negative.astype(np.uint64) << np.uint64(9)) | np.minimum(magnitude, np.uint64(511))
        packed = np.where(others, (packed << np.uint64(10)) | field, packed)
    return packed.astype(np.uint32)


def decompress_quaternion(compressed: int) -> tuple[float, float, float, float]:
    """One uint32 compressed quaternion -> (x, y, z, w); the largest component comes out positive.

    Scalar on purpose: the commander decodes one setpoint packet at a time.
    """
    largest = (compressed >> 30) & 0x3
    components = [0.0, 0.0, 0.0, 0.0]
    remaining = compressed
    squares = 0.0
    for index in (3, 2, 1, 0):
        if index == largest:
            continue
        value = (remaining & 0x1FF) / 511.0 / math.sqrt(2.0)
        components[index] = -value if (remaining >> 9) & 1 else value
        squares += value * value
        remaining >>= 10
    components[largest] = math.sqrt(max(0.0, 1.0 - squares))
    return tuple(components)


def _rotate_to_body(quaternions_xyzw: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """(N, 3) world-frame vectors expressed in each drone's body frame (the transpose of its attitude's rotation)."""
    q = np.asarray(quaternions_xyzw, dtype=float)
    u, w = q[:, :3], q[:, 3:4]
    v = np.asarray(vectors, dtype=float)
    # R^T v = v - 2 w (u x v) + 2 u x (u x v) for a unit quaternion (u, w)
    uv = np.cross(u, v)
    return v - 2.0 * w * uv + 2.0 * np.cross(u, uv)


def _anchor_distances(swarm: object) -> np.ndarray:
    """(N, 8) distance from each drone to LPS anchors 0..7 (0 where the installation has no such anchor), m."""
    distances = np.zeros((np.asarray(swarm.truth_position).shape[0], LOCO_ANCHOR_SLOTS))
    anchors = swarm.anchors
    for k, anchor_id in enumerate(anchors.ids):
        if 0 <= int(anchor_id) < LOCO_ANCHOR_SLOTS:
            offset = np.asarray(swarm.truth_position, dtype=float) - np.asarray(anchors.positions[k], dtype=float)
            distances[:, int(anchor_id)] = np.linalg.norm(offset, axis=1)
    return distances


def _anchor_state(swarm: object) -> np.ndarray:
    """(N,) ranging.state: bit k set for every anchor id k < 16 the installation has."""
    mask = sum(1 << int(a) for a in swarm.anchors.ids if 0 <= int(a) < 16)
    return np.full(np.asarray(swarm.truth_position).shape[0], float(mask))


# Log feeds: name -> (N,) or (N, k) array of the swarm in the unit the firmware logs, before `scale`.
FEEDS: dict[str, Callable[[object], np.ndarray]] = {
    "est_position": lambda s: s.est_position,
    "est_velocity": lambda s: s.est_velocity,
    "est_velocity_body": lambda s: _rotate_to_body(s.est_quaternion, s.est_velocity),
    "est_acceleration": lambda s: s.est_acceleration,
    "est_acceleration_g": lambda s: np.asarray(s.est_acceleration, dtype=float) / STANDARD_GRAVITY,
    "est_quaternion": lambda s: s.est_quaternion,
    "est_quaternion_compressed": lambda s: compress_quaternions(np.asarray(s.est_quaternion, dtype=float)).astype(float),
    "est_rpy_deg": lambda s: s.est_rpy_deg,  # the swarm keeps the CF2 pitch sign
    "kalman_variance": lambda s: s.kalman_variance,
    "thrust_cmd": lambda s: s.thrust_cmd,
    "motor_cmd": lambda s: s.motor_cmd,
    "gyro_deg": lambda s: s.gyro_deg,
    "acc_g": lambda s: s.acc_g,
    "vbat": lambda s: s.vbat,
    "pm_state": lambda s: s.pm_state,
    "supervisor_info": lambda s: s.supervisor_info,
    "supervisor_flag": lambda s: (np.asarray(s.supervisor_info, dtype=np.int64)[:, None] >> np.arange(16)) & 1,
    "loco_mode": lambda s: s.loco_mode,
    "link_up": lambda s: s.link_up,
    "anchor_distance": _anchor_distances,
    "anchor_state": _anchor_state,
    "logged_tdoa": lambda s: s.logged_tdoa,
    "mem_tester_write_errors": lambda s: s.mem_tester_write_errors,  # firmware state, given to sample() by the firmware
}
LOCO_ANCHOR_SLOTS = 8  # ranging.distance0..7: CONFIG_DECK_LOCO_NR_OF_ANCHORS defaults to 8


@dataclass(frozen=True)
class LogVariable:
    """One log TOC entry: its firmware name, stored type (0x20 when core), and the feed it reads from the swarm."""

    group: str
    name: str
    type_code: int
    feed: str | None = None
    column: int | None = None
    scale: float = 1.0
    value: float = 0.0
    core: bool = False

    @property
    def complete_name(self) -> str:
        return f"{self.group}.{self.name}"

    def source(self, swarm: object) -> np.ndarray:
        """(N,) this variable for every drone in its stored unit (already scaled), before the type cast."""
        if self.feed is None:
            return np.full(int(np.asarray(swarm.link_up).shape[0]), self.value)
        values = np.asarray(FEEDS[self.feed](swarm), dtype=float)
        if self.column is not None:
            values = values[:, self.column]
        return values * self.scale


def _log_variables() -> tuple[LogVariable, ...]:
    """The log TOC in firmware order, from firmware_params/firmware_toc.yaml."""
    variables = []
    for v in load_firmware_toc().logs:
        if v.feed is not None and v.feed not in FEEDS:
            raise TocError(f"log variable {v.group}.{v.name} reads the unknown feed {v.feed!r}; known: {', '.join(sorted(FEEDS))}")
        variables.append(LogVariable(v.group, v.name, v.type_code, v.feed, v.column, v.scale, v.value, v.core))
    return tuple(variables)


class LogToc:
    """The log TOC: ids are indices into `variables`; sample() reads every variable for every drone at once."""

    def __init__(self, variables: Sequence[LogVariable] | None = None):
        self.variables = tuple(variables) if variables is not None else _log_variables()
        for variable in self.variables:
            _check_name(variable.group, variable.name)
            if variable.type_code not in LOG_TYPES:
                raise TocError(f"log variable {variable.complete_name} has unknown type code {variable.type_code}")
        self.crc = _grouped_crc(
            [(v.group, v.name, v.type_code) for v in self.variables], LOG_GROUP_START, LOG_GROUP_STOP
        )
        self.items = tuple(
            toc_item_reply(i, v.type_code, v.group, v.name) for i, v in enumerate(self.variables)
        )
        self.ids = {v.complete_name: i for i, v in enumerate(self.variables)}
        self._stored = Conversion.of([LOG_TYPES[v.type_code][0] for v in self.variables])

    def __len__(self) -> int:
        return len(self.variables)

    def sample(self, swarm: object, needed: Sequence[int], firmware_state: Mapping[str, np.ndarray] | None = None) -> np.ndarray:
        """(N, V) the needed log variables of every drone in their stored unit and type (other columns 0).

        Each swarm array is read once per sample, however many variables it feeds; firmware_state
        holds the (N,) arrays that feeds read from the firmware's own services instead of the swarm.
        """
        arrays = _ArrayCache(swarm, firmware_state or {})
        stored = np.zeros((arrays.n_drones, len(self.variables)))
        if needed:
            needed = list(needed)
            raw = np.stack([self.variables[index].source(arrays) for index in needed], axis=1)
            stored[:, needed] = Conversion(self._stored.low[needed], self._stored.high[needed], self._stored.integer[needed]).apply(raw)
        return stored


class _ArrayCache:
    """The swarm's arrays (and anchor layout) as attributes, each property evaluated at most once (they are computed on access)."""

    def __init__(self, swarm: object, firmware_state: Mapping[str, np.ndarray]):
        self._swarm = swarm
        self._values: dict[str, np.ndarray] = {name: np.asarray(value) for name, value in firmware_state.items()}
        self.n_drones = int(np.asarray(swarm.link_up).shape[0])

    def __getattr__(self, name: str) -> np.ndarray:
        values = self.__dict__["_values"]
        if name not in values:
            value = getattr(self.__dict__["_swarm"], name)
            values[name] = np.asarray(value) if isinstance(value, np.ndarray) else value
        return values[name]


# ---------------------------------------------------------------- param TOC


@dataclass(frozen=True)
class ParamEntry:
    """One param TOC entry: firmware name, TOC type byte (with extended/read-only bits) and struct format."""

    group: str
    name: str
    type_byte: int
    persistent: bool
    readonly: bool

    @property
    def complete_name(self) -> str:
        return f"{self.group}.{self.name}"

    @property
    def fmt(self) -> str:
        return "<" + PARAM_TYPES[self.type_byte & 0x0F]

    @property
    def size(self) -> int:
        return struct.calcsize(self.fmt)

    @property
    def is_float(self) -> bool:
        return self.fmt[-1] in "efd"


class ParamToc:
    """The param TOC built from a ParamStore: names in store order, type bytes from each spec."""

    def __init__(self, entries: Sequence[ParamEntry]):
        self.entries = tuple(entries)
        for entry in self.entries:
            _check_name(entry.group, entry.name)
            if entry.type_byte & 0x0F not in PARAM_TYPES:
                raise TocError(f"param {entry.complete_name} has unknown type code {entry.type_byte:#04x}")
        self.crc = _grouped_crc(
            [(e.group, e.name, e.type_byte) for e in self.entries], PARAM_GROUP_START, PARAM_GROUP_STOP
        )
        self.items = tuple(toc_item_reply(i, e.type_byte, e.group, e.name) for i, e in enumerate(self.entries))
        self.ids = {e.complete_name: i for i, e in enumerate(self.entries)}

    def __len__(self) -> int:
        return len(self.entries)

    @classmethod
    def from_store(cls, store: object) -> "ParamToc":
        """Param TOC of a sim ParamStore: type code per spec, 0x10 when persistent, 0x20 when core, 0x40 when read-only."""
        entries = []
        for complete_name in store.names():
            spec = store.spec(complete_name)
            group, name = complete_name.split(".", 1)
            type_byte = int(spec.toc_type) | (PARAM_CORE if store.is_core(complete_name) else 0)
            entries.append(ParamEntry(group, name, type_byte, bool(spec.persistent), bool(spec.readonly)))
        return cls(entries)
