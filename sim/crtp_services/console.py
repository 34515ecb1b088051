"""Console, CRTP port 0: the text the firmware prints (DEBUG_PRINT) for cfclient's Console tab and cflib's Console.

Each drone prints the boot banner of system.c when a ground station opens a link (the first
packet of cflib's connect asks for the link source) and the supervisor's state messages of
supervisor.c as the simulated supervisor changes state. Text waits per drone until the next
datagram from its client, which cflib's 100 ms latency ping guarantees while connected.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from sim.control_stack import supervisor as sup
from sim.crtp_services import crtp

CHANNEL_TEXT = 0
MAX_PENDING_PACKETS = 64  # console.c drops text when the CRTP queue is full; the emulator keeps the newest
FLASH_KB = 1024  # STM32F405 flash size, the cpu.flash param

# supervisor.c postTransitionActions with auto-arming (the default build): state -> DEBUG_PRINT under "SUP".
SUPERVISOR_MESSAGES = {
    sup.EXCEPT_FREE_FALL: "SUP: free falling!\n",
    sup.LOCKED: "SUP: Locked, reboot required\n",
    sup.CRASHED: "SUP: Crashed, recovery required\n",
}


def banner(device_type: str, version: str, cpu_id: tuple[int, int, int], flash_kb: int) -> str:
    """The lines system.c prints at boot: rule, device, release, CPU id (id2 id1 id0) and flash, self test."""
    id0, id1, id2 = cpu_id
    return (
        "SYS: ----------------------------\n"
        f"SYS: {device_type} is up and running!\n"
        f"SYS: Production release {version}\n"
        f"SYS: I am 0x{id2:08X}{id1:08X}{id0:08X} and I have {flash_kb}KB of flash!\n"
        "SYS: Self test passed!\n"
    )


def packets_of(text: str) -> list[bytes]:
    """Console datagrams of `text`: at most 30 bytes each, a packet ending at every newline as console.c flushes."""
    packets = []
    for line in text.splitlines(keepends=True):
        data = line.encode("ascii", errors="replace")
        packets.extend(crtp.frame(crtp.PORT_CONSOLE, CHANNEL_TEXT, data[k:k + crtp.MAX_PAYLOAD])
                       for k in range(0, len(data), crtp.MAX_PAYLOAD))
    return packets


class ConsoleService:
    """Console text of N drones: queued per drone, taken with the replies to the drone's next datagram."""

    port = crtp.PORT_CONSOLE

    def __init__(self, n_drones: int, banners: list[str]):
        self._pending = [deque(maxlen=MAX_PENDING_PACKETS) for _ in range(n_drones)]
        self.banners = banners
        self._state = np.full(n_drones, -1, dtype=np.int64)  # the supervisor state last seen (-1: none yet)
        self.printed = np.zeros(n_drones, dtype=np.int64)  # (N,) console packets handed to a client

    def handle(self, drone: int, channel: int, payload: bytes) -> list[bytes]:
        """The console only goes from the Crazyflie to the PC."""
        raise crtp.MalformedPacket("the console port takes no requests")

    def print(self, drone: int, text: str) -> None:
        """Queue text on one drone's console."""
        self._pending[drone].extend(packets_of(text))

    def link_opened(self, drone: int) -> None:
        """A ground station started connecting: it is shown the boot banner (and not text from earlier links)."""
        self._pending[drone].clear()
        self.print(drone, self.banners[drone])

    def observe_supervisor(self, state: np.ndarray) -> None:
        """Print the supervisor's message for every drone whose (N,) state just changed to one that has one."""
        changed = np.flatnonzero((state != self._state) & (self._state >= 0))
        for drone in changed.tolist():
            message = SUPERVISOR_MESSAGES.get(int(state[drone]))
            if message is not None:
                self.print(drone, message)
        self._state = np.array(state, dtype=np.int64)

    def take(self, drone: int) -> list[bytes]:
        """The console datagrams waiting for one drone's client (emptied)."""
        pending = self._pending[drone]
        if not pending:
            return []
        packets = list(pending)
        pending.clear()
        self.printed[drone] += len(packets)
        return packets
