"""Commander services: generic setpoints and the meta channel (CRTP port 7), legacy roll/pitch/yaw/thrust (port 3).

The firmware zeroes a setpoint before decoding, so each packet type fully defines the setpoint
it gives the simulated commander; legacy types 1, 2 and 5 carry a negated yaw rate.
"""

from __future__ import annotations

import struct

import numpy as np

from sim.crtp_services import crtp
from sim.crtp_services.toc import decompress_quaternion

CHANNEL_GENERIC_SETPOINT = 0
CHANNEL_META = 1
CHANNEL_LEGACY_RPYT = 0

TYPE_STOP = 0
TYPE_VELOCITY_WORLD_LEGACY = 1
TYPE_ZDISTANCE_LEGACY = 2
TYPE_CPPM = 3
TYPE_ALTHOLD = 4
TYPE_HOVER_LEGACY = 5
TYPE_FULL_STATE = 6
TYPE_POSITION = 7
TYPE_VELOCITY_WORLD = 8
TYPE_ZDISTANCE = 9
TYPE_HOVER = 10
TYPE_MANUAL = 11

META_NOTIFY_SETPOINT_STOP = 0

FOUR_FLOATS = struct.Struct("<ffff")
FULL_STATE = struct.Struct("<hhhhhhhhhIhhh")  # mm, mm/s, mm/s^2, compressed quaternion, mrad/s
MANUAL = struct.Struct("<fffHB")
LEGACY_RPYT = struct.Struct("<fffH")
MILLI = 1000.0


class GenericCommanderService:
    """Decodes generic setpoints (7/0) and notify-setpoint-stop (7/1) into the simulated commander's calls."""

    port = crtp.PORT_COMMANDER_GENERIC

    def __init__(self, swarm: object):
        self.swarm = swarm

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if channel == CHANNEL_META:
            crtp.require_length(payload, 5, what="notify-setpoint-stop")
            if payload[0] != META_NOTIFY_SETPOINT_STOP:
                raise crtp.MalformedPacket(f"unknown commander meta command {payload[0]}")
            self.swarm.notify_setpoint_stop(drone)
            return []
        if channel != CHANNEL_GENERIC_SETPOINT:
            raise crtp.MalformedPacket(f"commander channel {channel} is not used")
        if not payload:
            raise crtp.MalformedPacket("setpoint without a type byte")
        kind, body = payload[0], payload[1:]
        swarm = self.swarm
        if kind == TYPE_STOP:
            crtp.require_length(body, 0, what="stop setpoint")
            swarm.send_stop(drone)
        elif kind == TYPE_FULL_STATE:
            crtp.require_length(body, FULL_STATE.size, what="full-state setpoint")
            fields = FULL_STATE.unpack(body)
            values = np.asarray(fields[:9], dtype=float) / MILLI
            quaternion = np.asarray(decompress_quaternion(fields[9]))
            rates_rad = np.asarray(fields[10:], dtype=float) / MILLI
            swarm.send_full_state(drone, values[0:3], values[3:6], values[6:9], quaternion, rates_rad)
        elif kind == TYPE_MANUAL:
            crtp.require_length(body, MANUAL.size, what="manual setpoint")
            roll, pitch, yawrate, thrust_percent, rate_mode = MANUAL.unpack(body)
            crtp.require_finite((roll, pitch, yawrate), "manual setpoint")
            swarm.send_manual(drone, roll, pitch, yawrate, thrust_percent, bool(rate_mode))
        elif kind in (TYPE_VELOCITY_WORLD_LEGACY, TYPE_ZDISTANCE_LEGACY, TYPE_HOVER_LEGACY,
                      TYPE_POSITION, TYPE_VELOCITY_WORLD, TYPE_ZDISTANCE, TYPE_HOVER):
            crtp.require_length(body, FOUR_FLOATS.size, what=f"setpoint type {kind}")
            a, b, c, d = FOUR_FLOATS.unpack(body)
            crtp.require_finite((a, b, c, d), f"setpoint type {kind}")
            if kind == TYPE_POSITION:
                swarm.send_position(drone, a, b, c, d)
            elif kind == TYPE_VELOCITY_WORLD:
                swarm.send_velocity_world(drone, a, b, c, d)
            elif kind == TYPE_VELOCITY_WORLD_LEGACY:
                swarm.send_velocity_world(drone, a, b, c, -d)
            elif kind == TYPE_ZDISTANCE:
                swarm.send_zdistance(drone, a, b, c, d)
            elif kind == TYPE_ZDISTANCE_LEGACY:
                swarm.send_zdistance(drone, a, b, -c, d)
            elif kind == TYPE_HOVER:
                swarm.send_hover(drone, a, b, c, d)
            else:
                swarm.send_hover(drone, a, b, -c, d)
        else:
            # CPPM emulation (3) and alt-hold (4) come from RC receivers, not cflib; the sim has no such modes.
            raise crtp.MalformedPacket(f"setpoint type {kind} is not emulated")
        return []


class LegacyCommanderService:
    """Legacy RPYT setpoints (3/0): roll, pitch (cflib sends it negated), yaw rate, thrust 0..65535."""

    port = crtp.PORT_COMMANDER

    def __init__(self, swarm: object):
        self.swarm = swarm

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if channel != CHANNEL_LEGACY_RPYT:
            raise crtp.MalformedPacket(f"legacy commander channel {channel} is not used")
        crtp.require_length(payload, LEGACY_RPYT.size, what="roll/pitch/yaw/thrust setpoint")
        roll, pitch, yawrate, thrust = LEGACY_RPYT.unpack(payload)
        crtp.require_finite((roll, pitch, yawrate), "roll/pitch/yaw/thrust setpoint")
        self.swarm.send_legacy_rpyt(drone, roll, pitch, yawrate, thrust)  # the sim negates the yaw rate as the firmware does
        return []
