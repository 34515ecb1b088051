"""The local Rerun viewer a live flight streams to: found on 127.0.0.1 or started there, never on other interfaces."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
from pathlib import Path

VIEWER_PORT = 9876  # Rerun's default, so a viewer the pilot started with plain `rerun` is found too
VIEWER_START_TIMEOUT_S = 15.0
POLL_S = 0.1


class ViewerUnavailable(RuntimeError):
    """No Rerun viewer could be reached or started on this machine."""


def viewer_url(port: int = VIEWER_PORT) -> str:
    """The gRPC address of the local viewer's message proxy."""
    return f"rerun+http://127.0.0.1:{port}/proxy"


def viewer_listening(port: int = VIEWER_PORT) -> bool:
    """True when something accepts connections on 127.0.0.1:port."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.settimeout(POLL_S)
        return probe.connect_ex(("127.0.0.1", port)) == 0


def rerun_executable() -> str:
    """The viewer binary shipped in the rerun-sdk wheel, else the `rerun` on PATH.

    The wheel's binary comes first: a `rerun` on PATH is often a wrapper script (pip's entry
    point, a pyenv shim) whose child would outlive a terminate() sent to the wrapper.
    """
    import rerun_cli

    bundled = Path(rerun_cli.__file__).resolve().parent / "rerun"
    if bundled.exists():
        return str(bundled)
    from_path = shutil.which("rerun")
    if from_path is not None:
        return from_path
    raise ViewerUnavailable("the Rerun viewer is not installed; run `pip install rerun-sdk`")


def ensure_viewer(port: int = VIEWER_PORT) -> str:
    """Connect to the viewer already on 127.0.0.1:port, or start one bound to 127.0.0.1 only; returns its URL.

    Rerun's own spawn() starts the viewer listening on every interface, which a flight ground
    station must not do, so the viewer is started here with --bind 127.0.0.1. It outlives the
    flight (the pilot closes its window); the wait for it to listen is bounded.
    """
    if viewer_listening(port):
        return viewer_url(port)
    command = [rerun_executable(), "--bind", "127.0.0.1", "--port", str(port), "--expect-data-soon",
               "--hide-welcome-screen"]
    viewer = subprocess.Popen(
        command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True, env=os.environ.copy(),
    )
    deadline = time.monotonic() + VIEWER_START_TIMEOUT_S
    while time.monotonic() < deadline:
        if viewer_listening(port):
            return viewer_url(port)
        if viewer.poll() is not None:
            raise ViewerUnavailable(
                f"the Rerun viewer exited at start (code {viewer.returncode}); it needs a display and a GPU "
                "driver (or Mesa's lavapipe)"
            )
        time.sleep(POLL_S)
    viewer.terminate()
    raise ViewerUnavailable(f"the Rerun viewer did not listen on 127.0.0.1:{port} within {VIEWER_START_TIMEOUT_S:.0f} s")
