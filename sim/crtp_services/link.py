"""Link service, CRTP port 15: source string, echo (cflib's latency ping), sink, null packets and the UDP scan probe."""

from __future__ import annotations

from sim.crtp_services import crtp
from sim.crtp_services.console import ConsoleService

CHANNEL_ECHO = 0
CHANNEL_SOURCE = 1
CHANNEL_SINK = 2
CHANNEL_NULL = 3

SOURCE_STRING = b"Bitcraze Crazyflie"  # crtpservice.c: strcpy into a zero-filled 30-byte reply


class LinkService:
    """Answers 15/0 echo unchanged, 15/1 with the 30-byte source string, and a bare scan probe with a null packet.

    The source request opens cflib's connect sequence, so it is where the console shows a new link its banner.
    """

    port = crtp.PORT_LINK

    def __init__(self, console: ConsoleService | None = None):
        self.console = console

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The replies to one datagram on `channel` of this port (none when the firmware sends none)."""
        if channel == CHANNEL_ECHO:
            return [crtp.frame(crtp.PORT_LINK, CHANNEL_ECHO, payload)]
        if channel == CHANNEL_SOURCE:
            if self.console is not None:
                self.console.link_opened(drone)
            return [crtp.frame(crtp.PORT_LINK, CHANNEL_SOURCE, SOURCE_STRING.ljust(crtp.MAX_PAYLOAD, b"\0"))]
        if channel == CHANNEL_NULL and not payload:
            # cflib's UDP scan sends a lone 0xFF and accepts any reply; the firmware itself drops null packets.
            return [crtp.frame(crtp.PORT_LINK, CHANNEL_NULL, b"")]
        if channel == CHANNEL_SINK:
            return []  # the firmware swallows the sink channel
        raise crtp.MalformedPacket("a null packet with a payload")  # the firmware drops it
