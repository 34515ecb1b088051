"""Supervisor service, CRTP port 9 (protocol 12): arm, recover, emergency stop and its watchdog, state flags."""

from __future__ import annotations

import struct

from sim.crtp_services import crtp

CHANNEL_INFO = 0
CHANNEL_COMMAND = 1

CMD_ARM = 0x01
CMD_RECOVER = 0x02
CMD_EMERGENCY_STOP = 0x03
CMD_EMERGENCY_STOP_WATCHDOG = 0x04

INFO_FIRST_FLAG = 0x01  # 0x01..0x0B: one flag each, bit (cmd - 1) of the bitfield
INFO_LAST_FLAG = 0x0B
INFO_BITFIELD = 0x0C
REPLY_BIT = 0x80


class SupervisorService:
    """Answers flag and bitfield queries from the simulated supervisor and forwards its commands."""

    port = crtp.PORT_SUPERVISOR

    def __init__(self, swarm: object):
        self.swarm = swarm

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if not payload:
            raise crtp.MalformedPacket("supervisor packet without a command byte")
        command = payload[0]
        if channel == CHANNEL_INFO:
            crtp.require_length(payload, 1, what="supervisor info request")
            info = int(self.swarm.info(drone))
            if command == INFO_BITFIELD:
                reply = struct.pack("<BH", command | REPLY_BIT, info)
            elif INFO_FIRST_FLAG <= command <= INFO_LAST_FLAG:
                reply = bytes((command | REPLY_BIT, (info >> (command - 1)) & 1))
            else:
                raise crtp.MalformedPacket(f"unknown supervisor info request {command}")
            return [crtp.frame(crtp.PORT_SUPERVISOR, CHANNEL_INFO, reply)]
        if channel == CHANNEL_COMMAND:
            if command == CMD_ARM:
                crtp.require_length(payload, 2, what="arm request")
                answer = self.swarm.arm(drone, bool(payload[1]))
                if answer is None:
                    return []  # the sim says the packet never reached the drone
                success, armed = answer
                return [crtp.frame(crtp.PORT_SUPERVISOR, CHANNEL_COMMAND, bytes((CMD_ARM | REPLY_BIT, bool(success), bool(armed))))]
            if command == CMD_RECOVER:
                answer = self.swarm.recover(drone)
                if answer is None:
                    return []
                success, recovered = answer
                return [crtp.frame(crtp.PORT_SUPERVISOR, CHANNEL_COMMAND, bytes((CMD_RECOVER | REPLY_BIT, bool(success), bool(recovered))))]
            if command == CMD_EMERGENCY_STOP:
                self.swarm.emergency_stop(drone)
                return []
            if command == CMD_EMERGENCY_STOP_WATCHDOG:
                self.swarm.emergency_stop_keepalive(drone)
                return []
            raise crtp.MalformedPacket(f"unknown supervisor command {command}")
        raise crtp.MalformedPacket(f"supervisor channel {channel} is not used")
