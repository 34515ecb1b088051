"""Localization service, CRTP port 6: external position, LPP short packets (anchor positions), emergency stop."""

from __future__ import annotations

import struct

from sim.crtp_services import crtp

CHANNEL_EXTERNAL_POSITION = 0
CHANNEL_GENERIC = 1

GENERIC_LPP_SHORT = 0x02
GENERIC_EMERGENCY_STOP = 0x03
GENERIC_EMERGENCY_STOP_WATCHDOG = 0x04
GENERIC_EXTERNAL_POSE = 0x08

LPP_ANCHOR_POSITION = 0x01
LPP_ANCHOR_POSITION_BYTES = 13  # type + x, y, z float32, the length the anchor accepts
LPP_MAX_BYTES = 28  # what fits after the generic type and destination bytes


class LocalizationService:
    """Feeds external positions and anchor positions to the simulated drone; answers LPP packets with `02 id 1`."""

    port = crtp.PORT_LOCALIZATION

    def __init__(self, swarm: object):
        self.swarm = swarm

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if channel == CHANNEL_EXTERNAL_POSITION:
            crtp.require_length(payload, 12, what="external position")
            position = struct.unpack("<fff", payload)
            crtp.require_finite(position, "external position")
            self.swarm.external_position(drone, *position)
            return []
        if channel != CHANNEL_GENERIC:
            raise crtp.MalformedPacket(f"localization channel {channel} is not emulated")
        if not payload:
            raise crtp.MalformedPacket("localization packet without a type byte")
        kind = payload[0]
        if kind == GENERIC_LPP_SHORT:
            crtp.require_length(payload, 3, 2 + LPP_MAX_BYTES, what="LPP short packet")
            anchor_id, lpp = payload[1], payload[2:]
            queued = True  # other LPP types only concern the anchor's own radio; they are queued alike
            if lpp[0] == LPP_ANCHOR_POSITION and len(lpp) == LPP_ANCHOR_POSITION_BYTES:
                position = struct.unpack_from("<fff", lpp, 1)
                crtp.require_finite(position, "anchor position")
                queued = bool(self.swarm.set_anchor_position(drone, anchor_id, *position))
            return [crtp.frame(crtp.PORT_LOCALIZATION, CHANNEL_GENERIC, bytes((GENERIC_LPP_SHORT, anchor_id, queued)))]
        if kind == GENERIC_EMERGENCY_STOP:
            self.swarm.emergency_stop(drone)
            return []
        if kind == GENERIC_EMERGENCY_STOP_WATCHDOG:
            self.swarm.emergency_stop_keepalive(drone)
            return []
        if kind == GENERIC_EXTERNAL_POSE:
            crtp.require_length(payload, 1 + 28, what="external pose")
            x, y, z = struct.unpack_from("<fff", payload, 1)
            crtp.require_finite((x, y, z), "external pose")
            self.swarm.external_position(drone, x, y, z)  # the simulated estimator fuses position only
            return []
        raise crtp.MalformedPacket(f"localization packet type {kind} is not emulated")
