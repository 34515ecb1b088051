"""Memory service, CRTP port 4: the memories firmware 2026.08 registers on a Crazyflie 2.1 with a Loco deck.

In registration order (mem.c memoryRegisterHandler, called from configblockInit, commanderInit,
memInit, deckInit and the Loco deck driver): the I2C EEPROM holding the config block, the
trajectory memory, the memory tester, the Loco deck's 1-wire memory, the deck memory and LOCO2.
A read or write the memory refuses is answered with status EIO, as crtp_mem.c does.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping
from typing import Protocol
from zlib import crc32

from sim.crtp_services import crtp
from sim.crtp_services.trajectory_memory import TrajectoryMemory

CHANNEL_INFO = 0
CHANNEL_READ = 1
CHANNEL_WRITE = 2

INFO_NUMBER = 0x01
INFO_DETAILS = 0x02

MEM_TYPE_I2C = 0x00
MEM_TYPE_OW = 0x01
MEM_TYPE_TRAJ = 0x12
MEM_TYPE_LOCO2 = 0x13
MEM_TYPE_TESTER = 0x15
MEM_TYPE_DECK_MEM = 0x19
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


EEPROM_SIZE = 0x1FFF  # eeprom.h
CONFIG_MAGIC = b"0xBC"  # the config block starts with these four characters (configblockeeprom.c)
CONFIG_VERSION = 1
RADIO_CHANNEL = 80  # the factory defaults of an unconfigured Crazyflie
RADIO_SPEED_2M = 2
RADIO_ADDRESS = 0xE7E7E7E7E7
MEM_TESTER_SIZE = 0x1000  # mem.c
RESET_PARAM = "memTst.resetW"
OW_MAX_SIZE = 112  # ow.h
OW_HEADER_MAGIC = 0xEB
LOCO_DECK_VID = 0xBC
LOCO_DECK_PID = 0x06
LOCO_DECK_NAME = b"bcLoco"  # the Loco deck driver's name (locodeck.c)
OW_ELEMENT_NAME = 1
DECK_MAX_COUNT = 4  # deck_core.h
DECK_MEM_MAX_SIZE = 0x10000000
DECK_MEM_VERSION = 3
DECK_MEM_INFO_SECTION = 1 + 2 * DECK_MAX_COUNT * 0x20  # version byte, primary and secondary info per deck


def config_block() -> bytes:
    """The config block (version 1): magic, version, radio channel and speed, pitch and roll trim, radio address, checksum.

    The checksum is the byte sum of everything before it, modulo 256, as cflib's I2CElement checks it.
    """
    body = CONFIG_MAGIC + struct.pack("<BBBffBI", CONFIG_VERSION, RADIO_CHANNEL, RADIO_SPEED_2M, 0.0, 0.0,
                                      RADIO_ADDRESS >> 32, RADIO_ADDRESS & 0xFFFFFFFF)
    return body + bytes((sum(body) % 256,))


def loco_deck_one_wire() -> bytes:
    """The Loco deck's 1-wire memory: header (magic, used pins, VID, PID, CRC) and the board-name element (CRC)."""
    header = struct.pack("<BIBB", OW_HEADER_MAGIC, 0, LOCO_DECK_VID, LOCO_DECK_PID)
    header += bytes((crc32(header) & 0xFF,))
    elements = bytes((OW_ELEMENT_NAME, len(LOCO_DECK_NAME))) + LOCO_DECK_NAME
    block = bytes((0, len(elements))) + elements
    return (header + block + bytes((crc32(block) & 0xFF,))).ljust(OW_MAX_SIZE, b"\xff")


class Memory(Protocol):
    """One registered memory: its type and size; reads and writes per drone, None / False when refused."""

    kind: int
    size: int

    def read(self, drone: int, address: int, length: int) -> bytes | None: ...

    def write(self, drone: int, address: int, data: bytes) -> bool: ...


class StoredMemory:
    """A memory that keeps what is written, one image per drone: the EEPROM and the trajectory memory."""

    def __init__(self, kind: int, images: list[bytearray]):
        self.kind = kind
        self.size = len(images[0])
        self.images = images

    def read(self, drone: int, address: int, length: int) -> bytes | None:
        if address + length > self.size:
            return None
        return bytes(self.images[drone][address:address + length])

    def write(self, drone: int, address: int, data: bytes) -> bool:
        if address + len(data) > self.size:
            return False
        self.images[drone][address:address + len(data)] = data
        return True


class MemoryTester:
    """The memory tester (mem.c): byte k reads as k & 0xFF; a write whose bytes differ from that counts one error.

    The count is the log variable memTst.errCntW; the first write after the param memTst.resetW
    is set clears it and sets the param back to 0, as the firmware's shared variables do.
    """

    kind = MEM_TYPE_TESTER
    size = MEM_TESTER_SIZE

    def __init__(self, params: object, n_drones: int):
        self.params = params
        self.write_errors = [0] * n_drones

    def read(self, drone: int, address: int, length: int) -> bytes:
        return bytes((address + k) & 0xFF for k in range(length))

    def write(self, drone: int, address: int, data: bytes) -> bool:
        if self.params.get(drone, RESET_PARAM):
            self.params.set_internal(drone, RESET_PARAM, 0)
            self.write_errors[drone] = 0
        if data != self.read(drone, address, len(data)):
            self.write_errors[drone] += 1
        return True


class ReadOnlyMemory:
    """A memory whose content is fixed: the Loco deck's 1-wire EEPROM as the emulator serves it."""

    def __init__(self, kind: int, content: bytes):
        self.kind = kind
        self.size = len(content)
        self.content = content

    def read(self, drone: int, address: int, length: int) -> bytes | None:
        if address + length > self.size:
            return None
        return self.content[address:address + length]

    def write(self, drone: int, address: int, data: bytes) -> bool:
        return False


class DeckMemory:
    """The deck memory (deck_memory.c): version 3 and one info pair per deck whose driver has a memory definition.

    The Loco deck driver has none, so its info slots read as zeros (not valid) and the deck
    areas refuse reads and writes; decks are found through their 1-wire memories.
    """

    kind = MEM_TYPE_DECK_MEM
    size = DECK_MEM_MAX_SIZE * (DECK_MAX_COUNT + 1)

    def read(self, drone: int, address: int, length: int) -> bytes | None:
        if address + length > DECK_MEM_INFO_SECTION:
            return None
        info = bytes((DECK_MEM_VERSION,)).ljust(DECK_MEM_INFO_SECTION, b"\0")
        return info[address:address + length]

    def write(self, drone: int, address: int, data: bytes) -> bool:
        return False


class LocoMemory2:
    """LOCO2 (MEM_TYPE_LOCO2.md): the anchors drone i's tag knows, read-only."""

    kind = MEM_TYPE_LOCO2
    size = LOCO2_SIZE

    def __init__(self, swarm: object):
        self.swarm = swarm

    def read(self, drone: int, address: int, length: int) -> bytes | None:
        if address + length > self.size:
            return None
        return loco2_image(self.swarm.known_anchor_positions(drone), address, length)

    def write(self, drone: int, address: int, data: bytes) -> bool:
        return False


def firmware_memories(swarm: object, n_drones: int, trajectories: TrajectoryMemory) -> list[Memory]:
    """The memories in the order firmware 2026.08 registers them on a Crazyflie 2.1 with a Loco deck (ids 0..5)."""
    eeprom = [bytearray(config_block().ljust(EEPROM_SIZE, b"\xff")) for _ in range(n_drones)]
    return [
        StoredMemory(MEM_TYPE_I2C, eeprom),
        StoredMemory(MEM_TYPE_TRAJ, trajectories.images),
        MemoryTester(swarm.params, n_drones),
        ReadOnlyMemory(MEM_TYPE_OW, loco_deck_one_wire()),
        DeckMemory(),
        LocoMemory2(swarm),
    ]


class MemService:
    """The memory list and reads and writes of each memory; what a memory refuses is answered with EIO."""

    port = crtp.PORT_MEM

    def __init__(self, swarm: object, trajectories: TrajectoryMemory):
        self.memories = firmware_memories(swarm, trajectories.n_drones, trajectories)

    @property
    def write_errors(self) -> list[int]:
        """Per drone, the memory tester's write error count (log memTst.errCntW)."""
        return self.memory(MEM_TYPE_TESTER).write_errors

    def memory(self, kind: int) -> Memory:
        """The first registered memory of this type."""
        return next(memory for memory in self.memories if memory.kind == kind)

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if not payload:
            raise crtp.MalformedPacket("memory packet without a command byte")
        if channel == CHANNEL_INFO:
            command = payload[0]
            if command == INFO_NUMBER:
                crtp.require_length(payload, 1, what="memory count request")
                return [crtp.frame(crtp.PORT_MEM, CHANNEL_INFO, bytes((INFO_NUMBER, len(self.memories))))]
            if command == INFO_DETAILS:
                crtp.require_length(payload, 2, what="memory details request")
                if payload[1] >= len(self.memories):
                    return [crtp.frame(crtp.PORT_MEM, CHANNEL_INFO, payload[:2])]
                memory = self.memories[payload[1]]
                details = struct.pack("<BBBI", INFO_DETAILS, payload[1], memory.kind, memory.size) + SERIAL
                return [crtp.frame(crtp.PORT_MEM, CHANNEL_INFO, details)]
            raise crtp.MalformedPacket(f"unknown memory info command {command}")
        if channel == CHANNEL_READ:
            crtp.require_length(payload, 6, what="memory read")
            mem_id, address, length = struct.unpack("<BIB", payload)
            head = payload[:5]
            data = None
            if mem_id < len(self.memories) and length <= MAX_READ:
                data = self.memories[mem_id].read(drone, address, length)
            if data is None:
                return [crtp.frame(crtp.PORT_MEM, CHANNEL_READ, head + bytes((crtp.EIO,)))]
            return [crtp.frame(crtp.PORT_MEM, CHANNEL_READ, head + bytes((0,)) + data)]
        if channel == CHANNEL_WRITE:
            if len(payload) < 5:
                raise crtp.MalformedPacket("memory write without id and address")
            mem_id, address = struct.unpack("<BI", payload[:5])
            written = mem_id < len(self.memories) and self.memories[mem_id].write(drone, address, payload[5:])
            return [crtp.frame(crtp.PORT_MEM, CHANNEL_WRITE, payload[:5] + bytes((0 if written else crtp.EIO,)))]
        raise crtp.MalformedPacket(f"memory channel {channel} is not used")
