"""numba's njit for the ground station's per-pair kernels: cached on disk, no fastmath, so results are bit-identical run to run.

A kernel may call only kernels of its own module: numba's cache checks the caller's source
file alone, so a helper edited in another module would otherwise leave stale machine code.
"""

from __future__ import annotations

from collections.abc import Callable

try:
    import numba
except ImportError as exc:
    raise ImportError(
        "cfswarm compiles the flocking tick's pair kernels and the simulator's loop with numba, which is not "
        "installed; run `pip install numba`"
    ) from exc


def kernel(function: Callable) -> Callable:
    """Compile `function` to machine code (no Python objects inside), cached across runs."""
    return numba.njit(cache=True, fastmath=False, nogil=True)(function)


def inlined_kernel(function: Callable) -> Callable:
    """A small kernel that numba inlines into its callers in the same module."""
    return numba.njit(cache=True, fastmath=False, nogil=True, inline="always")(function)
