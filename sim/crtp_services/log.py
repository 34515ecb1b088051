"""Log service, CRTP port 5: TOC v2, block create/append/start/stop/delete/reset and timed data packets.

Block state is kept as arrays over (drone, slot) so finding the blocks due in a tick is one
comparison; due blocks with the same layout are packed together for every drone at once.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from sim.crtp_services import crtp
from sim.crtp_services.toc import LOG_TYPES, Conversion, LogToc

CHANNEL_TOC = 0
CHANNEL_CONTROL = 1
CHANNEL_DATA = 2

TOC_GET_ITEM = 0x02
TOC_GET_INFO = 0x03

CONTROL_CREATE_V1 = 0x00
CONTROL_APPEND_V1 = 0x01
CONTROL_DELETE = 0x02
CONTROL_START = 0x03
CONTROL_STOP = 0x04
CONTROL_RESET = 0x05
CONTROL_CREATE = 0x06
CONTROL_APPEND = 0x07
CONTROL_START_V2 = 0x08

MAX_BLOCKS = 16
MAX_OPERATIONS = 128
MAX_BLOCK_BYTES = 26  # 30-byte payload minus block id and 24-bit timestamp
PERIOD_UNIT_MS = 10
ENTRY_BYTES = 3  # settings u8 + variable id u16
RAW_MEMORY_ID = 0xFFFF
TIMESTAMP_MASK = 0xFFFFFF


@dataclass(frozen=True)
class BlockLayout:
    """What a block sends: TOC indices and fetch types; packs rows of stored values into data payloads."""

    variables: tuple[int, ...]
    fetch_types: tuple[int, ...]

    @property
    def size(self) -> int:
        return sum(struct.calcsize(LOG_TYPES[t][0]) for t in self.fetch_types)

    @cached_property
    def _record(self) -> np.dtype:
        return np.dtype([("id", "u1"), ("ts", "u1", 3)] + [(f"v{j}", LOG_TYPES[t][1]) for j, t in enumerate(self.fetch_types)])

    @cached_property
    def _fetch(self) -> Conversion:
        return Conversion.of([LOG_TYPES[t][0] for t in self.fetch_types])

    def pack(self, block_ids: np.ndarray, timestamp_ms: int, stored: np.ndarray) -> list[bytes]:
        """Data payloads for k drones: block_ids (k,), stored (k, len(variables)) in stored types."""
        records = np.zeros(block_ids.shape[0], dtype=self._record)
        records["id"] = block_ids
        records["ts"] = np.frombuffer(struct.pack("<I", timestamp_ms & TIMESTAMP_MASK)[:3], dtype="u1")
        fetched = self._fetch.apply(stored)
        for j in range(len(self.fetch_types)):
            records[f"v{j}"] = fetched[:, j]
        raw = records.tobytes()
        width = self._record.itemsize
        return [raw[k * width:(k + 1) * width] for k in range(block_ids.shape[0])]


class LogService:
    """The log subsystem of N drones: 16 block slots each, 128 operations each, shared TOC."""

    port = crtp.PORT_LOG

    def __init__(self, toc: LogToc, n_drones: int):
        self.toc = toc
        self.n_drones = n_drones
        self.block_ids = np.full((n_drones, MAX_BLOCKS), -1, dtype=int)  # -1: free slot
        self.next_due_ms = np.full((n_drones, MAX_BLOCKS), np.inf)
        self.period_ms = np.zeros((n_drones, MAX_BLOCKS))
        self.run_once = np.zeros((n_drones, MAX_BLOCKS), dtype=bool)
        self.layouts: list[list[BlockLayout | None]] = [[None] * MAX_BLOCKS for _ in range(n_drones)]
        self.now_ms = 0.0
        self.toc_items_served = 0  # TOC item requests answered (none on a cache hit)

    # ---------------------------------------------------------------- packets from the client

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if not payload:
            raise crtp.MalformedPacket("log packet without a command byte")
        if channel == CHANNEL_TOC:
            return [crtp.frame(crtp.PORT_LOG, CHANNEL_TOC, self._toc_reply(payload))]
        if channel == CHANNEL_CONTROL:
            command = payload[0]
            block_id = payload[1] if len(payload) > 1 else 0
            if command == CONTROL_RESET:
                self.reset(drone)
                result = 0
            else:
                result = self._control(drone, command, payload)
            return [crtp.frame(crtp.PORT_LOG, CHANNEL_CONTROL, bytes((command, block_id, result)))]
        raise crtp.MalformedPacket(f"log channel {channel} does not take requests")

    def _toc_reply(self, payload: bytes) -> bytes:
        command = payload[0]
        if command == TOC_GET_INFO:
            crtp.require_length(payload, 1, what="log TOC info request")
            return struct.pack("<BHIBB", TOC_GET_INFO, len(self.toc), self.toc.crc, MAX_BLOCKS, MAX_OPERATIONS)
        if command == TOC_GET_ITEM:
            crtp.require_length(payload, 3, what="log TOC item request")
            (ident,) = struct.unpack_from("<H", payload, 1)
            if ident < len(self.toc):
                self.toc_items_served += 1
                return self.toc.items[ident]
            return bytes((TOC_GET_ITEM,))
        raise crtp.MalformedPacket(f"unknown log TOC command {command}")

    def _slot(self, drone: int, block_id: int) -> int | None:
        found = np.flatnonzero(self.block_ids[drone] == block_id)
        return int(found[0]) if found.size else None

    def _control(self, drone: int, command: int, payload: bytes) -> int:
        """Execute one control command; the firmware's result code (0 or an errno)."""
        if command in (CONTROL_CREATE_V1, CONTROL_APPEND_V1):
            return crtp.ENOEXEC  # the current firmware dropped v1 blocks
        if len(payload) < 2:
            return crtp.ENOENT
        block_id = payload[1]
        slot = self._slot(drone, block_id)
        if command == CONTROL_CREATE:
            if slot is not None:
                return crtp.EEXIST
            free = np.flatnonzero(self.block_ids[drone] < 0)
            if not free.size:
                return crtp.ENOMEM
            result, layout = self._extend(drone, BlockLayout((), ()), payload[2:])
            if result:
                return result
            slot = int(free[0])
            self.block_ids[drone, slot] = block_id
            self.layouts[drone][slot] = layout
            return 0
        if slot is None:
            return crtp.ENOENT
        if command == CONTROL_APPEND:
            result, layout = self._extend(drone, self.layouts[drone][slot], payload[2:])
            if not result:
                self.layouts[drone][slot] = layout
            return result
        if command == CONTROL_DELETE:
            self._free(drone, slot)
            return 0
        if command == CONTROL_START:
            if len(payload) < 3:
                return crtp.EINVAL
            self._start(drone, slot, payload[2] * PERIOD_UNIT_MS)
            return 0
        if command == CONTROL_START_V2:
            if len(payload) < 4:
                return crtp.EINVAL
            (period,) = struct.unpack_from("<H", payload, 2)
            self._start(drone, slot, period)
            return 0
        if command == CONTROL_STOP:
            self.next_due_ms[drone, slot] = np.inf
            return 0
        return crtp.ENOEXEC

    def _extend(self, drone: int, layout: BlockLayout, entries: bytes) -> tuple[int, BlockLayout]:
        """Layout with entries appended (trailing partial entries ignored, as the firmware's integer division does)."""
        variables, fetch_types = list(layout.variables), list(layout.fetch_types)
        for offset in range(0, len(entries) - ENTRY_BYTES + 1, ENTRY_BYTES):
            settings, ident = struct.unpack_from("<BH", entries, offset)
            if ident == RAW_MEMORY_ID or ident >= len(self.toc):
                return crtp.ENOENT, layout  # raw-memory variables are not emulated
            fetch = settings & 0x0F
            if fetch not in LOG_TYPES:
                return crtp.EINVAL, layout
            variables.append(ident)
            fetch_types.append(fetch)
        extended = BlockLayout(tuple(variables), tuple(fetch_types))
        if extended.size > MAX_BLOCK_BYTES:
            return crtp.E2BIG, layout
        if self._operations(drone) - len(layout.variables) + len(variables) > MAX_OPERATIONS:
            return crtp.ENOMEM, layout
        return 0, extended

    def _operations(self, drone: int) -> int:
        return sum(len(layout.variables) for layout in self.layouts[drone] if layout is not None)

    def _start(self, drone: int, slot: int, period_ms: int) -> None:
        self.run_once[drone, slot] = period_ms == 0
        self.period_ms[drone, slot] = period_ms
        self.next_due_ms[drone, slot] = self.now_ms + period_ms

    def _free(self, drone: int, slot: int) -> None:
        self.block_ids[drone, slot] = -1
        self.next_due_ms[drone, slot] = np.inf
        self.layouts[drone][slot] = None

    def reset(self, drone: int) -> None:
        """Delete every block of one drone (RESET, and what the firmware does when its link goes down)."""
        for slot in range(MAX_BLOCKS):
            self._free(drone, slot)

    # ---------------------------------------------------------------- timed data

    def variables_due(self, due: np.ndarray) -> list[int]:
        """TOC indices read by the blocks marked in due (N, 16)."""
        needed: set[int] = set()
        for drone, slot in zip(*np.nonzero(due)):
            needed.update(self.layouts[drone][slot].variables)
        return sorted(needed)

    def due_packets(self, now_ms: float, stored: np.ndarray, link_up: np.ndarray) -> list[tuple[int, bytes]]:
        """(drone, datagram) for every block due at now_ms; stored: (N, V) from LogToc.sample; link_up: (N,) bool."""
        self.now_ms = now_ms
        due = (self.next_due_ms <= now_ms) & link_up[:, None]
        if not due.any():
            return []
        drones, slots = np.nonzero(due)
        groups: dict[BlockLayout, list[int]] = {}
        for k, (drone, slot) in enumerate(zip(drones.tolist(), slots.tolist())):
            groups.setdefault(self.layouts[drone][slot], []).append(k)
        packets: list[tuple[int, bytes]] = []
        timestamp = int(now_ms)
        for layout, members in groups.items():
            index = np.asarray(members)
            rows = drones[index]
            values = stored[rows][:, list(layout.variables)] if layout.variables else np.zeros((index.size, 0))
            payloads = layout.pack(self.block_ids[rows, slots[index]], timestamp, values)
            packets.extend((int(d), crtp.frame(crtp.PORT_LOG, CHANNEL_DATA, p)) for d, p in zip(rows, payloads))
        period = self.period_ms[drones, slots]
        following = self.next_due_ms[drones, slots] + period
        following = np.where(following <= now_ms, now_ms + period, following)  # fell behind: no burst
        self.next_due_ms[drones, slots] = np.where(self.run_once[drones, slots], np.inf, following)
        return packets
