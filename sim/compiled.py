"""The compiler of the 1 kHz inner loop: numba's njit (a required dependency of the simulator).

The stabilizer loop runs every drone through its controller, mixer and rigid body at 1 kHz; at
a few drones the per-call overhead of numpy would dominate, so that loop is compiled. cache=True
keeps start-up short after the first run (the first compile takes a minute or two); fastmath is
off so results stay bit-identical from run to run.
"""

from __future__ import annotations

from collections.abc import Callable

try:
    import numba
except ImportError as exc:
    raise ImportError(
        "the Crazyflie simulator compiles its 1 kHz loop with numba, which is not installed; run `pip install numba`"
    ) from exc


def kernel(function: Callable) -> Callable:
    """Compile `function` with numba: no Python objects, cached on disk, no fastmath."""
    return numba.njit(cache=True, fastmath=False, nogil=True)(function)
