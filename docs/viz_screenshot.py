"""Make docs/viz-screenshot.png from a real recording: a simulated flight rendered by a headless Rerun viewer.

    python docs/viz_screenshot.py [--mission level-monitoring] [--at 50] [--out docs/viz-screenshot.png]

Flies the mission on the simulated Crazyflie swarm (`cfswarm fly --sim --fast --viz FILE.rrd`),
opens the recording in `rerun --headless` bound to 127.0.0.1, moves the time cursor to --at
seconds of flight time and saves the viewer's own screenshot. Needs a Vulkan driver; without a
GPU, Mesa's software one works (Debian: apt-get install mesa-vulkan-drivers).
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rerun.experimental import ViewerClient

from cfswarm.viz.paths import TIMELINE
from cfswarm.viz.viewer import rerun_executable, viewer_listening, viewer_url

WINDOW = "1600x900"
LOAD_TIMEOUT_S = 60.0
SETTLE_S = 12.0


def loaded_until(client: ViewerClient) -> float:
    """Flight time (s) up to which the viewer has the recording, once nothing is still loading."""
    state = client.get_state()
    if state.loading:
        return -1.0
    ends = [t.end for r in state.recordings for t in r.timelines if t.name == TIMELINE and t.end is not None]
    return max(ends, default=-1) / 1e9


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def wait_for(condition, timeout_s: float, what: str) -> None:
    """Poll condition() until it holds, at most timeout_s; fail naming what did not happen."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise SystemExit(f"timed out after {timeout_s:.0f} s waiting for {what}")
        time.sleep(0.2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mission", default="level-monitoring")
    parser.add_argument("--duration", type=float, default=30.0, help="flocking seconds to fly")
    parser.add_argument("--at", type=float, default=50.0, help="flight time of the screenshot (s)")
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent / "viz-screenshot.png"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        rrd = Path(folder) / "flight.rrd"
        subprocess.run(
            [sys.executable, "-m", "cfswarm.cli", "fly", "--sim", "--fast", "--quiet", "--mission", args.mission,
             "--duration", str(args.duration), "--record", str(Path(folder) / "flight.arrows"), "--viz", str(rrd)],
            check=True,
        )
        port = free_port()
        viewer = subprocess.Popen(
            [rerun_executable(), "--headless", "--bind", "127.0.0.1", "--port", str(port), "--window-size", WINDOW,
             str(rrd)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        try:
            wait_for(lambda: viewer_listening(port), LOAD_TIMEOUT_S, "the headless viewer to listen")
            client = ViewerClient.connect(viewer_url(port))
            wait_for(lambda: loaded_until(client) >= args.at, LOAD_TIMEOUT_S, "the recording to load")
            client.set_time(TIMELINE, duration=args.at, play_state="paused")
            client.take_screenshot()  # the first paint fetches the chunks at the cursor
            time.sleep(SETTLE_S)  # and the viewer's start-up notifications fade
            client.save_screenshot(str(Path(args.out).resolve()))
        finally:
            viewer.terminate()
            viewer.wait(timeout=10)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
