"""The CRTP router: decodes the header byte and hands the payload to the service of that port, nothing more."""

from __future__ import annotations

import struct
from collections.abc import Iterable
from typing import Protocol

import numpy as np

from sim.crtp_services import crtp
from sim.params import ParamError


class Service(Protocol):
    """One CRTP port's service: handle(drone, channel, payload) -> reply datagrams."""

    port: int

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """Reply datagrams to one payload on `channel`; MalformedPacket for what it cannot decode."""


class Router:
    """Dispatches datagrams by port; anything a service cannot decode is dropped and counted per drone."""

    def __init__(self, services: Iterable[Service], n_drones: int):
        self.services = {service.port: service for service in services}
        self.dropped = np.zeros(n_drones, dtype=np.int64)  # (N,) malformed or unexpected datagrams
        self.handled = np.zeros((n_drones, 16), dtype=np.int64)  # (N, port) datagrams a service accepted

    def route(self, drone: int, datagram: bytes) -> list[bytes]:
        """Replies to one datagram from the ground station to drone `drone` (an empty list when none is due)."""
        try:
            packet = crtp.parse(datagram)
            service = self.services.get(packet.port)
            if service is None:
                raise crtp.MalformedPacket(f"port {packet.port} has no service")
            replies = service.handle(drone, packet.channel, packet.payload)
        except (ValueError, OverflowError, struct.error, ParamError):
            # MalformedPacket is a ValueError; the others are a sim refusing a value it was sent.
            self.dropped[drone] += 1
            return []
        self.handled[drone, packet.port] += 1
        return replies
