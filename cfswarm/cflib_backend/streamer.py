"""The setpoint streamer: sends the newest batch of full-state setpoints from its own thread.

The control tick only hands over a batch; the link I/O (one cflib send per drone, each of
which may wait for the interpreter lock) happens here. A batch not yet sent when the next one
arrives is superseded, never queued: a drone only ever gets the newest reference.
"""

from __future__ import annotations

import logging
import threading

from cfswarm.cflib_backend.link import CHANNEL_SETPOINT, PORT_COMMANDER_GENERIC, DroneLink

logger = logging.getLogger(__name__)

CANCEL_WAIT_S = 1.0
CLOSE_WAIT_S = 2.0


class SetpointStreamer:
    """One worker thread sending (link, payload) batches to the generic commander port."""

    def __init__(self) -> None:
        self._condition = threading.Condition()
        self._pending: list[tuple[DroneLink, bytes]] | None = None
        self._busy = False
        self._closed = False
        self.batches_sent = 0
        self.batches_superseded = 0  # batches replaced by a newer one before they went out
        self._thread = threading.Thread(target=self._run, name="cfswarm-setpoints", daemon=True)
        self._thread.start()

    def submit(self, batch: list[tuple[DroneLink, bytes]]) -> None:
        """Hand over the newest setpoints; returns at once."""
        with self._condition:
            if self._pending is not None:
                self.batches_superseded += 1
            self._pending = batch
            self._condition.notify_all()

    def cancel(self, wait_s: float = CANCEL_WAIT_S) -> bool:
        """Drop any unsent batch and wait (bounded) for one being sent; True if the streamer is idle.

        Called before landing or stopping, so no setpoint overrides the high-level commander afterwards.
        """
        with self._condition:
            self._pending = None
            return self._condition.wait_for(lambda: not self._busy, wait_s)

    def close(self) -> None:
        """Stop the worker (bounded wait); safe to call twice."""
        with self._condition:
            self._closed = True
            self._pending = None
            self._condition.notify_all()
        self._thread.join(CLOSE_WAIT_S)

    def _run(self) -> None:
        while True:
            with self._condition:
                self._condition.wait_for(lambda: self._pending is not None or self._closed)
                if self._closed:
                    return
                batch, self._pending, self._busy = self._pending, None, True
            try:
                for link, payload in batch:
                    if not link.lost.is_set():
                        link.send_payload(PORT_COMMANDER_GENERIC, CHANNEL_SETPOINT, payload)
                self.batches_sent += 1
            except Exception:  # a broken link must not end the stream to the other drones
                logger.exception("sending setpoints failed")
            finally:
                with self._condition:
                    self._busy = False
                    self._condition.notify_all()
