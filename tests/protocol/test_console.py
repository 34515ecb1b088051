"""Console (CRTP port 0) through the real cflib: the boot banner on connect and the supervisor's messages."""

from __future__ import annotations

import threading

import numpy as np

from cflib.crazyflie import Crazyflie

from cfswarm.cflib_backend.transport import init_cflib_drivers
from cflib_harness import linked
from sim.control_stack import supervisor as sup
from sim.crtp_services.console import MAX_PENDING_PACKETS, ConsoleService, packets_of


class Collected:
    """Text cflib's Console callback delivered; wait_for blocks until a phrase has arrived."""

    def __init__(self):
        self.text = ""
        self._changed = threading.Condition()

    def add(self, text: str) -> None:
        with self._changed:
            self.text += text
            self._changed.notify_all()

    def wait_for(self, phrase: str, timeout_s: float = 5.0) -> bool:
        with self._changed:
            return self._changed.wait_for(lambda: phrase in self.text, timeout_s)


def test_connecting_shows_the_firmware_banner(one_drone, tmp_path):
    init_cflib_drivers()
    console = Collected()
    cf = Crazyflie(rw_cache=str(tmp_path))
    cf.console.receivedChar.add_callback(console.add)  # before connecting, as cfclient's Console tab is
    opened = threading.Event()
    cf.fully_connected.add_callback(lambda uri: opened.set())
    cf.open_link(one_drone.uris[0])  # returns at once; the connect runs on cflib's threads
    try:
        assert console.wait_for("SYS: Self test passed!\n")
        ids = [one_drone.swarm.params.get(0, f"cpu.id{k}") for k in range(3)]
        assert console.text == (
            "SYS: ----------------------------\n"
            "SYS: Crazyflie 2.1 is up and running!\n"
            "SYS: Production release 2026.08\n"
            f"SYS: I am 0x{ids[2]:08X}{ids[1]:08X}{ids[0]:08X} and I have 1024KB of flash!\n"
            "SYS: Self test passed!\n"
        )
        assert opened.wait(20.0)
    finally:
        cf.close_link()


def test_cflib_console_callback_receives_the_supervisors_messages(one_drone, cache_dir):
    console = Collected()
    with linked(one_drone.uris, cache_dir) as [link]:
        link.cf.console.receivedChar.add_callback(console.add)
        with one_drone.lock:  # the simulated supervisor locks the drone (setpoints stopped mid-flight)
            one_drone.firmware.console.observe_supervisor(np.array([sup.LOCKED]))
        assert console.wait_for("SUP: Locked, reboot required\n")


def test_supervisor_state_changes_print_the_firmware_messages():
    console = ConsoleService(2, ["", ""])
    console.observe_supervisor(np.array([sup.READY_TO_FLY, sup.READY_TO_FLY]))
    console.observe_supervisor(np.array([sup.FLYING, sup.EXCEPT_FREE_FALL]))
    console.observe_supervisor(np.array([sup.CRASHED, sup.LOCKED]))
    text = [b"".join(p[1:] for p in console.take(drone)).decode() for drone in range(2)]
    assert text == ["SUP: Crashed, recovery required\n", "SUP: free falling!\nSUP: Locked, reboot required\n"]
    assert console.take(0) == []


def test_console_packets_fit_crtp_and_end_at_newlines():
    packets = packets_of("x" * 45 + "\nshort\n")
    assert [len(p) - 1 for p in packets] == [30, 16, 6]
    assert all(p[0] == 0x00 for p in packets)


def test_a_console_nobody_reads_keeps_only_the_newest_text():
    console = ConsoleService(1, [""])
    for k in range(MAX_PENDING_PACKETS + 10):
        console.print(0, f"line {k}\n")
    packets = console.take(0)
    assert len(packets) == MAX_PENDING_PACKETS and packets[-1].endswith(f"line {MAX_PENDING_PACKETS + 9}\n".encode())
