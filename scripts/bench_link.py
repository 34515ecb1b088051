"""Benchmark the cflib link to emulated drones: connect time (cold, cached, sequential) and 100 Hz streaming.

For 3 and 10 drones served by `sim.serve` in a separate process (so the ground station and
the emulator do not share one interpreter lock), it measures:
  * time to connect all drones in parallel with an empty TOC cache, then with a warm cache,
    and a sequential connect (one drone after the other, warm cache) as the in-run baseline;
  * 100 Hz full-state setpoints to every drone with the 100 Hz state log block running:
    setpoint loss (batches the streamer sent vs setpoints the emulator counted), batches
    superseded before sending, log loss (from log timestamps), echo round-trip percentiles and
    ground-station tick time percentiles (states() + send()).
Ratios are printed against the sequential connect measured in this run and against the 52 s
cached connect a ROS-based peer reports for its cflib backend.

    python scripts/bench_link.py [--agents 3 10] [--seconds 10]
"""

from __future__ import annotations

import argparse
import multiprocessing
import struct
import tempfile
import time
from pathlib import Path

import numpy as np

from sim.loopback import free_base_port

PEER_CACHED_CONNECT_S = 52.0
RATE_HZ = 100.0
PORT_LINK, CHANNEL_ECHO = 15, 0


def run_server(n: int, base_port: int, control) -> None:
    """Child process: serve n drones until told to stop, then report the emulator's counters."""
    from sim.serve import serve

    with serve(n, base_port=base_port) as server:
        control.send("ready")
        while True:
            message = control.recv()
            if message == "counters":
                control.send(
                    {
                        "setpoints": server.firmware.router.handled[:, 7].copy(),
                        "dropped": server.firmware.dropped.copy(),
                        "slips": server.slips,
                    }
                )
            elif message == "stop":
                break


def connect_time(uris: list[str], cache_dir: Path) -> tuple[float, object]:
    from cfswarm.cflib_backend.transport import CflibTransport

    transport = CflibTransport(uris, connect_timeout_s=60.0, cache_dir=cache_dir, rate_hz=RATE_HZ)
    start = time.perf_counter()
    transport.connect()
    return time.perf_counter() - start, transport


def attach_echo_recorder(transport, round_trips: list[float]) -> None:
    """Record the round trip of every cflib latency ping (it carries time.time() of its sending)."""

    def on_echo(packet) -> None:
        data = bytes(packet.data)
        if len(data) == 9 and data[0] == 0:
            round_trips.append(time.time() - struct.unpack("<d", data[1:])[0])

    for link in transport.links:
        link.cf.add_header_callback(on_echo, PORT_LINK, CHANNEL_ECHO)


def stream(transport, seconds: float) -> dict:
    """Send full-state setpoints at 100 Hz for `seconds`; tick times and the number of ticks."""
    from cfswarm.swarm_state import References

    state = transport.states()
    hold = References.hold(np.nan_to_num(state.positions))
    ticks = int(seconds * RATE_HZ)
    tick_s = np.zeros(ticks)
    for k in range(ticks):
        start = time.perf_counter()
        transport.states()
        transport.send(hold)
        tick_s[k] = time.perf_counter() - start
        transport.advance(1.0 / RATE_HZ)
    return {"tick_s": tick_s, "sent": ticks}


def bench(n: int, seconds: float) -> None:
    base = free_base_port(n)
    parent, child = multiprocessing.Pipe()
    server = multiprocessing.Process(target=run_server, args=(n, base, child), daemon=True)
    server.start()
    try:
        assert parent.poll(600.0) and parent.recv() == "ready", "the emulator did not start"  # a cold numba cache compiles first
        uris = [f"udp://127.0.0.1:{base + i}" for i in range(n)]
        with tempfile.TemporaryDirectory() as cache:
            cache_dir = Path(cache)
            cold, transport = connect_time(uris, cache_dir)
            transport.close()
            cached, transport = connect_time(uris, cache_dir)
            transport.close()
            sequential = 0.0
            for uri in uris:
                seconds_one, single = connect_time([uri], cache_dir)
                sequential += seconds_one
                single.close()
            _, transport = connect_time(uris, cache_dir)
            round_trips: list[float] = []
            attach_echo_recorder(transport, round_trips)
            parent.send("counters")
            before = parent.recv()
            time.sleep(0.5)  # let the state log reach its rate
            sent_before, superseded_before = transport.streamer.batches_sent, transport.streamer.batches_superseded
            result = stream(transport, seconds)
            time.sleep(0.2)  # let the emulator process the last setpoints still in flight
            parent.send("counters")
            after = parent.recv()
            health = transport.health()
            sent = transport.streamer.batches_sent - sent_before
            superseded = transport.streamer.batches_superseded - superseded_before
            transport.close()
        setpoints = (after["setpoints"] - before["setpoints"]).astype(float)
        setpoint_loss = 1.0 - setpoints / sent  # of the batches the streamer sent (superseded ones never left)
        ticks_ms = result["tick_s"] * 1000.0
        period_ms = 1000.0 / RATE_HZ
        rtt_ms = np.asarray(round_trips) * 1000.0
        print(f"\n== {n} emulated drones ==")
        print(f"connect, cold cache      : {cold:6.2f} s")
        print(f"connect, warm cache      : {cached:6.2f} s   (target <= 2 s)")
        print(f"connect, sequential warm : {sequential:6.2f} s")
        print(f"  parallel vs sequential : {sequential / cached:6.1f}x faster")
        print(f"  vs ROS peer (52 s)     : {PEER_CACHED_CONNECT_S / cached:6.1f}x faster")
        print(f"100 Hz for {seconds:g} s: setpoint loss max {setpoint_loss.max() * 100:.3f} %, "
              f"log loss max {health.packet_loss.max() * 100:.3f} %  (target <= 0.1 %)")
        print(f"  setpoint batches: {result['sent']} ticks, {sent} sent, {superseded} superseded by a newer one "
              f"({superseded / result['sent'] * 100:.2f} %)")
        if rtt_ms.size:
            print(f"echo round trip ms       : p50 {np.percentile(rtt_ms, 50):.2f}  p95 {np.percentile(rtt_ms, 95):.2f}  "
                  f"p99 {np.percentile(rtt_ms, 99):.2f}  (n={rtt_ms.size})")
        print(f"tick (states+send) ms    : p50 {np.percentile(ticks_ms, 50):.3f}  p99 {np.percentile(ticks_ms, 99):.3f}  "
              f"= {np.percentile(ticks_ms, 99) / period_ms * 100:.1f} % of the {period_ms:g} ms period (target <= 25 %)")
        print(f"emulator slips (fell behind real time): {after['slips']}")
    finally:
        parent.send("stop")
        server.join(10.0)
        if server.is_alive():
            server.terminate()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, nargs="+", default=[3, 10])
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    for n in args.agents:
        bench(n, args.seconds)


if __name__ == "__main__":
    main()
