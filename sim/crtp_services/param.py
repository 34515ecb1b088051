"""Param service, CRTP port 2: TOC v2, read, write with effect on the simulated drone, misc commands.

Misc covers set-by-name, extended type, persistent store/get/clear and default values; a
write to a read-only param gets no reply, as in the firmware (cflib refuses it locally).
"""

from __future__ import annotations

import struct

from sim.crtp_services import crtp
from sim.crtp_services.toc import EXTENDED_PERSISTENT, PARAM_TYPES, ParamEntry, ParamToc
from sim.params import ParamError

CHANNEL_TOC = 0
CHANNEL_READ = 1
CHANNEL_WRITE = 2
CHANNEL_MISC = 3

TOC_GET_ITEM = 0x02
TOC_GET_INFO = 0x03

MISC_SET_BY_NAME = 0x00
MISC_VALUE_UPDATED = 0x01
MISC_GET_EXTENDED_TYPE = 0x02
MISC_PERSISTENT_STORE = 0x03
MISC_PERSISTENT_GET_STATE = 0x04
MISC_PERSISTENT_CLEAR = 0x05
MISC_GET_DEFAULT_VALUE = 0x06
MISC_GET_EXTENDED_TYPE_V2 = 0x07
MISC_GET_DEFAULT_VALUE_V2 = 0x08

PERSISTENT_NOT_STORED = 0
PERSISTENT_STORED = 1


def pack_value(entry: ParamEntry, value: float) -> bytes:
    """A param value in its wire type (ints truncated, as the firmware's C types hold them)."""
    return struct.pack(entry.fmt, float(value) if entry.is_float else int(value))


class ParamService:
    """Params of N drones from the sim's ParamStore; every write goes to the store and so to the drone."""

    port = crtp.PORT_PARAM

    def __init__(self, toc: ParamToc, store: object):
        self.toc = toc
        self.store = store
        self.refused_writes = 0
        self.toc_items_served = 0  # TOC item requests answered (none on a cache hit)

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if channel == CHANNEL_TOC:
            return [crtp.frame(crtp.PORT_PARAM, CHANNEL_TOC, self._toc_reply(payload))]
        if channel == CHANNEL_READ:
            return [crtp.frame(crtp.PORT_PARAM, CHANNEL_READ, self._read(drone, payload))]
        if channel == CHANNEL_WRITE:
            reply = self._write(drone, payload)
            return [] if reply is None else [crtp.frame(crtp.PORT_PARAM, CHANNEL_WRITE, reply)]
        replies = [crtp.frame(crtp.PORT_PARAM, CHANNEL_MISC, self._misc(drone, payload))]
        if payload[0] == MISC_SET_BY_NAME and replies[0][-1] == 0:
            # The write went through the firmware's own set path, which announces the new value.
            replies.append(self.value_updated(drone, self._name_of_set(payload)))
        return replies

    def _toc_reply(self, payload: bytes) -> bytes:
        if not payload:
            raise crtp.MalformedPacket("param TOC packet without a command byte")
        command = payload[0]
        if command == TOC_GET_INFO:
            crtp.require_length(payload, 1, what="param TOC info request")
            return struct.pack("<BHI", TOC_GET_INFO, len(self.toc), self.toc.crc)
        if command == TOC_GET_ITEM:
            crtp.require_length(payload, 3, what="param TOC item request")
            (ident,) = struct.unpack_from("<H", payload, 1)
            if ident < len(self.toc):
                self.toc_items_served += 1
                return self.toc.items[ident]
            return bytes((TOC_GET_ITEM,))
        raise crtp.MalformedPacket(f"unknown param TOC command {command}")

    def _entry(self, ident: int) -> ParamEntry | None:
        return self.toc.entries[ident] if ident < len(self.toc) else None

    def _read(self, drone: int, payload: bytes) -> bytes:
        crtp.require_length(payload, 2, what="param read")
        (ident,) = struct.unpack("<H", payload)
        entry = self._entry(ident)
        if entry is None:
            return struct.pack("<HB", ident, crtp.ENOENT)
        return struct.pack("<HB", ident, 0) + pack_value(entry, self.store.get(drone, entry.complete_name))

    def _write(self, drone: int, payload: bytes) -> bytes | None:
        if len(payload) < 2:
            raise crtp.MalformedPacket("param write without an id")
        (ident,) = struct.unpack_from("<H", payload)
        entry = self._entry(ident)
        if entry is None:
            return struct.pack("<HB", ident, crtp.ENOENT)
        crtp.require_length(payload, 2 + entry.size, what=f"write of {entry.complete_name}")
        if entry.readonly:
            self.refused_writes += 1
            return None
        (value,) = struct.unpack_from(entry.fmt, payload, 2)
        try:
            crtp.require_finite((value,), f"write of {entry.complete_name}")
            self.store.set(drone, entry.complete_name, value)
        except (ParamError, crtp.MalformedPacket):
            self.refused_writes += 1
            # Echo what the drone now holds, so the client's cache (and its read-back) sees the refusal.
            return payload[:2] + pack_value(entry, self.store.get(drone, entry.complete_name))
        return payload

    def value_updated(self, drone: int, complete_name: str) -> bytes:
        """The unsolicited 2/3 VALUE_UPDATED datagram the firmware sends when its own code changes a param."""
        ident = self.toc.ids[complete_name]
        entry = self.toc.entries[ident]
        body = struct.pack("<BH", MISC_VALUE_UPDATED, ident) + pack_value(entry, self.store.get(drone, complete_name))
        return crtp.frame(crtp.PORT_PARAM, CHANNEL_MISC, body)

    def _misc(self, drone: int, payload: bytes) -> bytes:
        if not payload:
            raise crtp.MalformedPacket("param misc packet without a command byte")
        command = payload[0]
        if command == MISC_SET_BY_NAME:
            return self._set_by_name(drone, payload)
        if command == MISC_VALUE_UPDATED:
            raise crtp.MalformedPacket("VALUE_UPDATED only goes from the Crazyflie to the PC")
        crtp.require_length(payload, 3, what="param misc request")
        (ident,) = struct.unpack_from("<H", payload, 1)
        head = payload[:3]
        entry = self._entry(ident)
        if command == MISC_GET_EXTENDED_TYPE:
            if entry is None or not entry.persistent:
                return head + bytes((crtp.ENOENT,))
            return head + bytes((EXTENDED_PERSISTENT,))
        if command == MISC_GET_EXTENDED_TYPE_V2:
            if entry is None or not entry.persistent:
                return head + bytes((crtp.ENOENT,))
            return head + bytes((0, EXTENDED_PERSISTENT))
        if command in (MISC_GET_DEFAULT_VALUE, MISC_GET_DEFAULT_VALUE_V2):
            if entry is None or entry.readonly:
                return head + bytes((crtp.ENOENT,))
            default = pack_value(entry, self.store.spec(entry.complete_name).default)
            return head + (bytes((0,)) if command == MISC_GET_DEFAULT_VALUE_V2 else b"") + default
        if command == MISC_PERSISTENT_STORE:
            if entry is None or not entry.persistent:
                return head + bytes((crtp.ENOENT,))
            self.store.persistent_store(drone, entry.complete_name)
            return head + bytes((0,))
        if command == MISC_PERSISTENT_CLEAR:
            if entry is None or not entry.persistent:
                return head + bytes((crtp.ENOENT,))
            self.store.persistent_clear(drone, entry.complete_name)
            return head + bytes((0,))
        if command == MISC_PERSISTENT_GET_STATE:
            if entry is None or not entry.persistent:
                return head + bytes((2,))
            is_stored, default, stored = self.store.persistent_get_state(drone, entry.complete_name)
            if not is_stored:
                return head + bytes((PERSISTENT_NOT_STORED,)) + pack_value(entry, default)
            return head + bytes((PERSISTENT_STORED,)) + pack_value(entry, default) + pack_value(entry, stored)
        raise crtp.MalformedPacket(f"unknown param misc command {command}")

    @staticmethod
    def _name_of_set(payload: bytes) -> str:
        group, name, _ = payload[1:].split(b"\0", 2)
        return f"{group.decode('ascii')}.{name.decode('ascii')}"

    def _set_by_name(self, drone: int, payload: bytes) -> bytes:
        """SET_BY_NAME: `00 group\\0 name\\0 type value` -> `00 group\\0 name\\0 err`."""
        parts = payload[1:].split(b"\0", 2)
        if len(parts) != 3 or not parts[2]:
            raise crtp.MalformedPacket("set-by-name needs group, name, type and value")
        group, name, rest = parts
        head = payload[: 1 + len(group) + 1 + len(name) + 1]
        try:
            complete_name = f"{group.decode('ascii')}.{name.decode('ascii')}"
        except UnicodeDecodeError:
            return head + bytes((crtp.ENOENT,))
        ident = self.toc.ids.get(complete_name)
        if ident is None:
            return head + bytes((crtp.ENOENT,))
        entry = self.toc.entries[ident]
        type_code = rest[0]
        if (type_code & 0x0F) != (entry.type_byte & 0x0F) or type_code & 0x0F not in PARAM_TYPES:
            return head + bytes((crtp.EINVAL,))
        if entry.readonly:
            return head + bytes((crtp.EACCES,))
        if len(rest) - 1 != entry.size:
            return head + bytes((crtp.EINVAL,))
        (value,) = struct.unpack_from(entry.fmt, rest, 1)
        try:
            crtp.require_finite((value,), f"write of {complete_name}")
            self.store.set(drone, complete_name, value)
        except (ParamError, crtp.MalformedPacket):
            return head + bytes((crtp.EINVAL,))
        return head + bytes((0,))
