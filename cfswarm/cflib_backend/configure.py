"""Pre-flight configuration over cflib: params written and verified by read-back, LPS anchors written and verified.

Everything is issued to all drones at once and waited for with one deadline, so configuring
ten drones takes about as long as one.
"""

from __future__ import annotations

import struct
import threading
import time
from collections.abc import Mapping

import numpy as np
from cflib.crazyflie.mem import MemoryElement
from cflib.crazyflie.param import ParamTocElement

from cfswarm.cflib_backend.link import DroneLink, run_on_links
from cfswarm.transport import TransportError
from firmware_params import AnchorLayout

LPP_ANCHOR_POSITION = 0x01
ANCHOR_REPEATS = 5  # Bitcraze's set_positions tool: LPP has no acknowledgement, so repeat
ANCHOR_REPEAT_INTERVAL_S = 0.5
ANCHOR_SEND_MARGIN_S = 2.0
FLOAT_TYPES = ("<f", "<d", "<e")


def _expected(element: ParamTocElement, value: float) -> float:
    """The value a param of this type holds after writing `value` (float32 rounding for floats)."""
    if element.pytype in FLOAT_TYPES:
        return float(np.frombuffer(struct.pack(element.pytype, float(value)), dtype=element.pytype)[0])
    return float(int(value))


def check_params(links: list[DroneLink], params: Mapping[str, float]) -> None:
    """Refuse, before writing anything, params a drone lacks, read-only ones and non-integers for integer params."""
    for link in links:
        toc = link.cf.param.toc
        for name, value in params.items():
            element = toc.get_element_by_complete_name(name)
            if element is None:
                raise TransportError(
                    f"drone {link.index} ({link.uri}) has no param {name}; check the name in the param file "
                    "or update the drone's firmware"
                )
            if element.access == ParamTocElement.RO_ACCESS:
                raise TransportError(f"param {name} is read-only on drone {link.index} ({link.uri}); remove it from the param file")
            if element.pytype not in FLOAT_TYPES and float(value) != int(value):
                raise TransportError(f"param {name} is an integer on the drone; {value} cannot be written, use a whole number")


def write_params(links: list[DroneLink], params: Mapping[str, float], timeout_s: float) -> None:
    """Write every param to every drone, read each back, and raise TransportError listing any mismatch."""
    check_params(links, params)
    if not params:
        return
    lock = threading.Lock()
    updates: dict[tuple[int, str], list[str]] = {}
    done = threading.Event()
    pending = len(links) * len(params)

    def watcher(index: int):
        def on_update(name: str, value: str) -> None:
            nonlocal pending
            with lock:
                values = updates.setdefault((index, name), [])
                values.append(value)
                if len(values) == 2:  # the write's echo, then the explicit read
                    pending -= 1
                    if pending == 0:
                        done.set()
        return on_update

    callbacks = []
    for link in links:
        callback = watcher(link.index)
        for name in params:
            group, short = name.split(".", 1)
            link.cf.param.add_update_callback(group=group, name=short, cb=callback)
            callbacks.append((link, group, short, callback))
    try:
        for link in links:
            for name, value in params.items():
                link.cf.param.set_value(name, str(value))
                link.cf.param.request_param_update(name)
        done.wait(timeout_s)
    finally:
        for link, group, short, callback in callbacks:
            link.cf.param.remove_update_callback(group=group, name=short, cb=callback)
    problems = []
    for link in links:
        toc = link.cf.param.toc
        for name, value in params.items():
            values = updates.get((link.index, name), [])
            if len(values) < 2:
                problems.append(f"drone {link.index} ({link.uri}) did not confirm {name}")
                continue
            read = float(values[-1])
            if read != _expected(toc.get_element_by_complete_name(name), value):
                problems.append(f"drone {link.index} ({link.uri}) holds {name} = {values[-1]}, not {value}")
    if problems:
        raise TransportError("param read-back failed, not flying: " + "; ".join(problems))


def write_anchors(links: list[DroneLink], anchors: AnchorLayout) -> None:
    """Send every anchor position through every drone as LPP short packets, 5 rounds 0.5 s apart (about 2 s in all).

    Each drone gets its own thread, so all drones and anchors go out together and a dead link
    becomes an error instead of a hang.
    """
    packets = [
        (int(anchor_id), struct.pack("<Bfff", LPP_ANCHOR_POSITION, *map(float, position)))
        for anchor_id, position in zip(anchors.ids, anchors.positions)
    ]

    def send_rounds(link: DroneLink) -> None:
        for repeat in range(ANCHOR_REPEATS):
            if repeat:
                time.sleep(ANCHOR_REPEAT_INTERVAL_S)
            for anchor_id, packet in packets:
                link.cf.loc.send_short_lpp_packet(anchor_id, packet)

    stuck = run_on_links(links, send_rounds, ANCHOR_REPEATS * ANCHOR_REPEAT_INTERVAL_S + ANCHOR_SEND_MARGIN_S, "anchor upload")
    if stuck:
        raise TransportError(f"anchor positions could not be sent through drones {[link.index for link in stuck]}; "
                             "check their links and retry")


def verify_anchors(links: list[DroneLink], anchors: AnchorLayout, timeout_s: float) -> None:
    """Read every drone's LOCO2 memory (cflib LocoMemory2) and raise TransportError unless all anchors match."""
    finished = {link.index: threading.Event() for link in links}
    memories = {}
    for link in links:
        found = link.cf.mem.get_mems(MemoryElement.TYPE_LOCO2)
        if not found:
            raise TransportError(
                f"drone {link.index} ({link.uri}) has no Loco Positioning memory; is the LPS deck mounted?"
            )
        memory = found[0]
        memories[link.index] = memory
        event = finished[link.index]

        def ids_read(mem, event=event):
            if mem.nr_of_anchors == 0:
                event.set()
            else:
                mem.update_data(lambda _mem, event=event: event.set())

        memory.update_id_list(ids_read)
    deadline = time.monotonic() + timeout_s
    problems = []
    for link in links:
        if not finished[link.index].wait(max(0.0, deadline - time.monotonic())):
            problems.append(f"drone {link.index} ({link.uri}) did not return its anchor memory in time")
            continue
        data = memories[link.index].anchor_data
        for anchor_id, position in zip(anchors.ids, anchors.positions):
            anchor = data.get(int(anchor_id))
            expected = np.asarray(position, dtype=np.float32)
            if anchor is None or not anchor.is_valid:
                problems.append(f"drone {link.index} ({link.uri}) does not know anchor {anchor_id}")
            elif not np.array_equal(np.asarray(anchor.position, dtype=np.float32), expected):
                problems.append(
                    f"drone {link.index} ({link.uri}) has anchor {anchor_id} at {list(anchor.position)}, not {list(position)}"
                )
    if problems:
        raise TransportError(
            "anchor positions not confirmed, not flying: " + "; ".join(problems)
            + "; check the anchors are powered and in range, then retry"
        )
