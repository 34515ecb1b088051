"""Memory service, CRTP port 4: the memory list and the LOCO2 memory cflib's LocoMemory2 reads anchors from."""

from __future__ import annotations

import struct
from collections.abc import Mapping

from sim.firmware import crtp

CHANNEL_INFO = 0
CHANNEL_READ = 1
CHANNEL_WRITE = 2

INFO_NUMBER = 0x01
INFO_DETAILS = 0x02

MEM_TYPE_LOCO2 = 0x13
LOCO2_ID = 0  # the only memory the simulated drone exposes
LOCO2_SIZE = 0x2000 + 0x100 * 256  # id lists and one page per possible anchor id
LOCO2_ID_LIST = 0x0000
LOCO2_ACTIVE_ID_LIST = 0x1000
LOCO2_ANCHOR_BASE = 0x2000
LOCO2_PAGE = 0x100
MAX_READ = 24  # largest chunk per read reply (30 - id - address - status)
SERIAL = bytes(8)


def loco2_image(anchors: Mapping[int, tuple[tuple[float, float, float], bool]], address: int, length: int) -> bytes:
    """Bytes [address, address+length) of the LOCO2 memory for anchors {id: ((x, y, z), valid)}.

    Layout (MEM_TYPE_LOCO2.md): 0x0000 count + ids, 0x1000 active count + ids (the valid ones),
    0x2000 + 0x100*id x, y, z float32 and a valid byte.
    """
    out = bytearray(length)
    ids = sorted(int(i) for i in anchors)
    active = [i for i in ids if anchors[i][1]]
    pages = {LOCO2_ANCHOR_BASE + LOCO2_PAGE * anchor: struct.pack("<fff?", *map(float, anchors[anchor][0]), bool(anchors[anchor][1]))
             for anchor in ids}
    regions = [(LOCO2_ID_LIST, bytes((len(ids), *ids))), (LOCO2_ACTIVE_ID_LIST, bytes((len(active), *active))), *pages.items()]
    for start, content in regions:
        lo, hi = max(start, address), min(start + len(content), address + length)
        if lo < hi:
            out[lo - address:hi - address] = content[lo - start:hi - start]
    return bytes(out)


class MemService:
    """Memory list (one LOCO2 memory) and reads of it; writes are refused with EIO (the memory is read-only)."""

    port = crtp.PORT_MEM

    def __init__(self, swarm: object):
        self.swarm = swarm

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if not payload:
            raise crtp.MalformedPacket("memory packet without a command byte")
        if channel == CHANNEL_INFO:
            command = payload[0]
            if command == INFO_NUMBER:
                crtp.require_length(payload, 1, what="memory count request")
                return [crtp.frame(crtp.PORT_MEM, CHANNEL_INFO, bytes((INFO_NUMBER, 1)))]
            if command == INFO_DETAILS:
                crtp.require_length(payload, 2, what="memory details request")
                if payload[1] != LOCO2_ID:
                    return [crtp.frame(crtp.PORT_MEM, CHANNEL_INFO, payload[:2])]
                details = struct.pack("<BBBI", INFO_DETAILS, LOCO2_ID, MEM_TYPE_LOCO2, LOCO2_SIZE) + SERIAL
                return [crtp.frame(crtp.PORT_MEM, CHANNEL_INFO, details)]
            raise crtp.MalformedPacket(f"unknown memory info command {command}")
        if channel == CHANNEL_READ:
            crtp.require_length(payload, 6, what="memory read")
            mem_id, address, length = struct.unpack("<BIB", payload)
            head = payload[:5]
            if mem_id != LOCO2_ID or length > MAX_READ or address + length > LOCO2_SIZE:
                return [crtp.frame(crtp.PORT_MEM, CHANNEL_READ, head + bytes((crtp.EIO,)))]
            data = loco2_image(self.swarm.known_anchor_positions(drone), address, length)
            return [crtp.frame(crtp.PORT_MEM, CHANNEL_READ, head + bytes((0,)) + data)]
        if channel == CHANNEL_WRITE:
            if len(payload) < 5:
                raise crtp.MalformedPacket("memory write without id and address")
            return [crtp.frame(crtp.PORT_MEM, CHANNEL_WRITE, payload[:5] + bytes((crtp.EIO,)))]
        raise crtp.MalformedPacket(f"memory channel {channel} is not used")
