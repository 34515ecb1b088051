"""SIGINT and SIGTERM land the swarm, whatever signal dispositions the process inherited.

A flight started as a background job inherits SIGINT ignored, and a supervisor stops a process
with SIGTERM: both must still land every drone (exit 130 for SIGINT, 143 for SIGTERM), a second
signal emergency-stops, and once the swarm is down a late signal must not cut the record short.
"""

from __future__ import annotations

import signal
from types import FrameType, TracebackType

SIGTERM_REASON = "SIGTERM: the ground station was told to stop"
CTRL_C_REASON = "Ctrl-C from the pilot"


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be: the runner lands the swarm the same way."""


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated(SIGTERM_REASON)


def interrupt_reason(interrupt: KeyboardInterrupt) -> str:
    """Why the flight stopped, from the interrupt's type alone: a signal caught inside a codec (numpy reading a cached
    .npz decodes its names as cp437) comes out with the codec's words in its message."""
    return SIGTERM_REASON if isinstance(interrupt, Terminated) else CTRL_C_REASON


class LandingSignals:
    """While entered, SIGINT raises KeyboardInterrupt and SIGTERM raises Terminated; the inherited handlers come back on exit."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self._previous: dict[int, object] = {}

    def __enter__(self) -> LandingSignals:
        self._previous = {signum: signal.getsignal(signum) for signum in self.SIGNALS}
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, _raise_terminated)
        return self

    def hold(self) -> None:
        """The swarm is down: from here a signal is ignored, so closing the record and the links is not cut short."""
        for signum in self.SIGNALS:
            signal.signal(signum, signal.SIG_IGN)

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
