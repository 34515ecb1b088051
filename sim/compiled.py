"""The compiler the 1 kHz inner loop uses: numba's njit when installed, else plain numpy.

The kernels are written once, as array-over-drones numpy code, so the same source runs
compiled (fast for a few drones, where per-call overhead dominates) or interpreted (the
same numbers, slower). cache=True keeps start-up short after the first run.
"""

from __future__ import annotations

from collections.abc import Callable

try:
    import numba
except ImportError:
    numba = None

COMPILED = numba is not None


def kernel(function: Callable) -> Callable:
    """Compile `function` with numba (no fastmath: results stay bit-identical run to run)."""
    if numba is None:
        return function
    return numba.njit(cache=True, fastmath=False, nogil=True)(function)
