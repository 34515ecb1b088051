"""Echo round trips through cflib: one packet on the link port's echo channel (crtpservice.c answers 15/0 in kind)."""

from __future__ import annotations

import struct
import threading
import time

from cflib.crtp.crtpstack import CRTPPacket, CRTPPort

ECHO_CHANNEL = 0


def echo_all(crazyflies: list, sequence: int, timeout_s: float = 5.0) -> tuple[float, dict[str, float]]:
    """Send one echo numbered sequence (0..255) through each connected Crazyflie and wait for the answers.

    Returns the monotonic time the echoes went out and the time each drone's answer arrived, by
    URI (a drone that did not answer within timeout_s is missing). The payload is cflib's own ping
    layout, so its link statistics can read the answers too.
    """
    answered: dict[str, float] = {}
    everyone = threading.Event()

    def listener(uri: str):
        def on_packet(packet: CRTPPacket) -> None:
            if packet.channel == ECHO_CHANNEL and packet.data[:1] == bytes((sequence,)) and uri not in answered:
                answered[uri] = time.monotonic()
                if len(answered) == len(crazyflies):
                    everyone.set()
        return on_packet

    callbacks = [(cf, listener(cf.link_uri)) for cf in crazyflies]
    for cf, callback in callbacks:
        cf.add_port_callback(CRTPPort.LINKCTRL, callback)
    sent = time.monotonic()
    try:
        for cf in crazyflies:
            packet = CRTPPacket()
            packet.set_header(CRTPPort.LINKCTRL, ECHO_CHANNEL)
            packet.data = struct.pack("<Bd", sequence, time.time())
            cf.send_packet(packet)
        everyone.wait(timeout_s)
    finally:
        for cf, callback in callbacks:
            cf.remove_port_callback(CRTPPort.LINKCTRL, callback)
    return sent, dict(answered)
