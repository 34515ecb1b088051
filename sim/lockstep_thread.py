"""The second half of a large swarm's lockstep, run in a thread of its own while the caller runs the first half.

Waking a sleeping thread costs tens of microseconds on a virtual machine, as much as a 50-drone
half's work in a 20 ms control tick; so between calls the thread polls for the next one inside
the compiled kernel, without the GIL, for a few milliseconds (longer than the rest of a control
tick), and parks on an Event only after that. sim.lockstep.run_lockstep says why the halves give
the whole swarm's numbers.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Sequence

import numpy as np

from sim.kernel_records import FixedKernel
from sim.lockstep import STOP, Handoff, LockstepState, finish, new_handoff, park, publish, run_lockstep, wait_done
from sim.random_pool import Pool

SERVE_POLLS = 10_000_000  # the thread's polls for the next call before it parks (about 3 ms)
WAIT_POLLS = 1_000_000  # the caller's polls for the end of a call between checks that the thread lives


class SecondHalf:
    """Drones lo..hi-1 of each lockstep call, in a worker thread.

    state is the worker's lockstep state (sim.lockstep.half_state), with its own copies of the
    arrays every call advances alike; copies pairs each of those with the swarm's array it is
    refreshed from before every call.
    """

    def __init__(self, state: LockstepState, copies: Sequence[tuple[np.ndarray, np.ndarray]], lo: int, hi: int):
        self.lo, self.hi = lo, hi
        self._state = state
        self._copies = list(copies)
        self._cursor = np.zeros(2, dtype=np.int64)
        self._handoff = new_handoff(SERVE_POLLS)
        self._job = 0
        self._joined = True
        self._pool: Pool | None = None
        self._wake = threading.Event()
        self._threads: list[threading.Thread] = []  # the running worker, if any
        self._failures: list[BaseException] = []
        weakref.finalize(self, _stop, self._handoff, self._wake, self._threads)

    def start(self, target_tick: int, pool: Pool) -> None:
        """Begin the call to target_tick with the random pool's arrays and cursor (a new pool array restarts the thread).

        A call whose join was interrupted (Ctrl-C) is waited for first.
        """
        if not self._joined:
            self.join()
        uniform, normal = pool.uniform, pool.normal
        if not self._threads or not self._threads[0].is_alive() or self._pool.uniform is not uniform or self._pool.normal is not normal:
            _stop(self._handoff, self._wake, self._threads)
            self._pool = Pool(uniform, normal, self._cursor)
            self._handoff.job[0] = self._handoff.done[0] = self._job
            self._handoff.parked[0] = 0
            thread = threading.Thread(
                target=_serve, name="cfswarm-lockstep", daemon=True,
                args=(self._handoff, (self._state, self._pool, self.lo, self.hi), self._wake, self._failures),
            )
            self._threads.append(thread)
            thread.start()
        for private, shared in self._copies:
            np.copyto(private, shared)
        np.copyto(self._cursor, pool.cursor)
        self._handoff.target[0] = target_tick
        self._job += 1
        self._joined = False
        if publish(self._handoff, self._job):
            self._wake.set()

    def join(self) -> None:
        """Wait for the call begun last; re-raises the worker's error.

        A Ctrl-C during the wait is held until the call ends (at most a few periods of work), so
        no caller writes the swarm's arrays while the worker still reads them.
        """
        interrupted = False
        done = False
        while not done and self._threads and self._threads[0].is_alive():
            try:
                done = wait_done(self._handoff, self._job, WAIT_POLLS)
            except KeyboardInterrupt:
                interrupted = True
        done = done or wait_done(self._handoff, self._job, 1)  # it may have finished and ended in between
        self._joined = True
        if interrupted:
            raise KeyboardInterrupt
        if self._failures:
            raise self._failures.pop()
        if not done:
            raise RuntimeError("the simulator's second lockstep thread ended in the middle of a call")

    def close(self) -> None:
        """End the worker thread; safe to call twice (start runs a new one)."""
        _stop(self._handoff, self._wake, self._threads)


def _serve(handoff: Handoff, arguments: tuple, wake: threading.Event, failures: list[BaseException]) -> None:
    """The worker: run calls until STOP, parking on wake whenever none comes for SERVE_POLLS polls."""
    run = FixedKernel(run_lockstep)
    while True:
        try:
            run(handoff, *arguments)
        except Exception as exc:  # the caller re-raises it
            failures.append(exc)
            finish(handoff)
            return
        if handoff.job[0] == STOP:
            return
        if not park(handoff):
            wake.wait()
            wake.clear()


def _stop(handoff: Handoff, wake: threading.Event, threads: list[threading.Thread]) -> None:
    """Tell the worker in threads (if any) to return, and wait for it."""
    if not threads or threads[0] is threading.current_thread():  # a finalizer run by the worker's own garbage collection
        return
    if publish(handoff, STOP):
        wake.set()
    threads.pop().join()
