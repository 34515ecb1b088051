"""Platform service, CRTP port 13: protocol and firmware version, device type, deprecated arm/recover."""

from __future__ import annotations

import struct

from sim.crtp_services import crtp

CHANNEL_COMMAND = 0
CHANNEL_VERSION = 1
CHANNEL_APP = 2

CMD_CONTINUOUS_WAVE = 0x00
CMD_ARM = 0x01
CMD_RECOVER = 0x02
CMD_USER_NOTIFICATION = 0x03

VERSION_PROTOCOL = 0x00
VERSION_FIRMWARE = 0x01
VERSION_DEVICE_TYPE = 0x02

PROTOCOL_VERSION = 12  # crtp.h in firmware 2026.08
FIRMWARE_VERSION = b"2026.08"
DEVICE_TYPE_NAME = b"Crazyflie 2.1"


class PlatformService:
    """Version queries (13/1) and the pre-protocol-12 arm and recover commands (13/0) of one fleet."""

    port = crtp.PORT_PLATFORM

    def __init__(self, swarm: object):
        self.swarm = swarm
        self.release = FIRMWARE_VERSION  # another one under a [sim.faults] firmware_version (sim.faults.present_release)

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if not payload:
            raise crtp.MalformedPacket("platform packet without a command byte")
        command = payload[0]
        if channel == CHANNEL_VERSION:
            if command == VERSION_PROTOCOL:
                reply = struct.pack("<Bi", VERSION_PROTOCOL, PROTOCOL_VERSION)
            elif command == VERSION_FIRMWARE:
                reply = bytes((VERSION_FIRMWARE,)) + self.release
            elif command == VERSION_DEVICE_TYPE:
                reply = bytes((VERSION_DEVICE_TYPE,)) + DEVICE_TYPE_NAME
            else:
                raise crtp.MalformedPacket(f"unknown platform version command {command}")
            return [crtp.frame(crtp.PORT_PLATFORM, CHANNEL_VERSION, reply)]
        if channel == CHANNEL_COMMAND:
            if command == CMD_CONTINUOUS_WAVE:
                crtp.require_length(payload, 2, what="continuous-wave command")
                return [crtp.frame(crtp.PORT_PLATFORM, CHANNEL_COMMAND, payload)]
            if command == CMD_ARM:
                crtp.require_length(payload, 2, what="arm command")
                answer = self.swarm.arm(drone, bool(payload[1]))
                if answer is None:
                    return []  # the sim says the packet never reached the drone
                success, armed = answer
                return [crtp.frame(crtp.PORT_PLATFORM, CHANNEL_COMMAND, bytes((CMD_ARM, bool(success), bool(armed))))]
            if command == CMD_RECOVER:
                answer = self.swarm.recover(drone)
                if answer is None:
                    return []
                success, recovered = answer
                return [crtp.frame(crtp.PORT_PLATFORM, CHANNEL_COMMAND, bytes((CMD_RECOVER, bool(success), bool(recovered))))]
            if command == CMD_USER_NOTIFICATION:
                return [crtp.frame(crtp.PORT_PLATFORM, CHANNEL_COMMAND, b"")]
            raise crtp.MalformedPacket(f"unknown platform command {command}")
        if channel == CHANNEL_APP:
            return []  # no app layer runs on the simulated drone
        raise crtp.MalformedPacket(f"platform channel {channel} is not used")
