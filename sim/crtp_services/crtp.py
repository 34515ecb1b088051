"""CRTP framing shared by every firmware service: header byte, ports, payload limit, error numbers."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

MAX_PAYLOAD = 30  # bytes after the header (CRTP_MAX_DATA_SIZE)

# Ports (crtp.h)
PORT_CONSOLE = 0
PORT_PARAM = 2
PORT_COMMANDER = 3
PORT_MEM = 4
PORT_LOG = 5
PORT_LOCALIZATION = 6
PORT_COMMANDER_GENERIC = 7
PORT_SETPOINT_HL = 8
PORT_SUPERVISOR = 9
PORT_PLATFORM = 13
PORT_LINK = 15

# Error numbers the firmware puts in replies (crtp_error_numbers.md)
ENOENT = 2
EIO = 5
E2BIG = 7
ENOEXEC = 8
ENOMEM = 12
EACCES = 13
EBUSY = 16
EEXIST = 17
EINVAL = 22

SCAN_PROBE = b"\xff"


class MalformedPacket(ValueError):
    """A datagram a service cannot decode (too short, too long, unknown command); it is dropped and counted."""


@dataclass(frozen=True)
class Packet:
    """One decoded CRTP packet: port 0..15, channel 0..3 and the payload (at most 30 bytes)."""

    port: int
    channel: int
    payload: bytes


def header(port: int, channel: int) -> int:
    """The header byte of a reply; the two reserved bits are left at 0 as the firmware does."""
    return ((port & 0x0F) << 4) | (channel & 0x03)


def frame(port: int, channel: int, payload: bytes) -> bytes:
    """One datagram: header byte followed by the payload (which must fit in 30 bytes)."""
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"CRTP payload of {len(payload)} bytes exceeds {MAX_PAYLOAD}")
    return bytes((header(port, channel),)) + payload


def parse(datagram: bytes) -> Packet:
    """Split a datagram into port, channel and payload; reserved header bits are ignored as cflib does."""
    if not datagram:
        raise MalformedPacket("empty datagram")
    if len(datagram) - 1 > MAX_PAYLOAD:
        raise MalformedPacket(f"payload of {len(datagram) - 1} bytes exceeds {MAX_PAYLOAD}")
    first = datagram[0]
    return Packet(first >> 4, first & 0x03, bytes(datagram[1:]))


def require_length(payload: bytes, minimum: int, maximum: int | None = None, what: str = "packet") -> None:
    """Raise MalformedPacket unless minimum <= len(payload) <= maximum (maximum defaults to minimum)."""
    maximum = minimum if maximum is None else maximum
    if not minimum <= len(payload) <= maximum:
        expected = str(minimum) if minimum == maximum else f"{minimum}..{maximum}"
        raise MalformedPacket(f"{what}: {len(payload)} bytes, expected {expected}")


def require_finite(values: Iterable[float], what: str) -> None:
    """Raise MalformedPacket if any decoded float is NaN or infinite.

    The firmware would pass such a value on to its controller; the emulator refuses it so one
    corrupt datagram cannot poison the simulated physics (cflib never sends one).
    """
    if not all(math.isfinite(v) for v in values):
        raise MalformedPacket(f"{what} carries a non-finite number")
