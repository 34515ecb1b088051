"""The compiler of the 1 kHz inner loop: numba's njit (a required dependency of the simulator).

The stabilizer loop runs every drone through its controller, mixer and rigid body at 1 kHz; at
a few drones the per-call overhead of numpy would dominate, so that loop is compiled. cache=True
keeps start-up short after the first run (the first compile takes a minute or two); fastmath is
off so results stay bit-identical from run to run.

numba's on-disk cache checks only the caller's own source file, not the kernels it calls from
other modules, so the cache directory is keyed by a hash of every kernel module: editing any of
them recompiles instead of silently running stale machine code.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path

try:
    import numba
    from numba import types
    from numba.extending import intrinsic
except ImportError as exc:
    raise ImportError(
        "the Crazyflie simulator compiles its 1 kHz loop with numba, which is not installed; run `pip install numba`"
    ) from exc

KERNEL_MODULES = (
    "compiled.py", "kernel_constants.py", "setpoint.py", "pid.py", "controller_pid.py",
    "controller_mellinger.py", "power_distribution.py", "dynamics.py", "stabilizer.py", "random_pool.py",
    "imu.py", "lps.py", "estimator.py", "supervisor.py", "battery.py", "commander.py", "lockstep.py", "wire.py",
)
_HERE = Path(__file__).resolve().parent
_SOURCE_HASH = hashlib.sha256(b"".join((_HERE / name).read_bytes() for name in KERNEL_MODULES)).hexdigest()[:16]


def _cache_root() -> Path:
    """sim/__pycache__ when writable (a source checkout), else the user's cache directory (a read-only install)."""
    local = _HERE / "__pycache__"
    try:
        local.mkdir(exist_ok=True)
    except OSError:
        return Path.home() / ".cache" / "cfswarm"
    return local if os.access(local, os.W_OK) else Path.home() / ".cache" / "cfswarm"


numba.config.CACHE_DIR = str(_cache_root() / f"numba-{_SOURCE_HASH}")


def kernel(function: Callable) -> Callable:
    """Compile `function` with numba: no Python objects, cached on disk, no fastmath."""
    return numba.njit(cache=True, fastmath=False, nogil=True)(function)


def inlined_kernel(function: Callable) -> Callable:
    """A kernel that numba inlines into its callers (the small helpers of the 1 kHz loop)."""
    return numba.njit(cache=True, fastmath=False, nogil=True, inline="always")(function)


@intrinsic
def borrowed(typingctx, array):
    """The same array without its reference count, for the arguments of a kernel's hot loops.

    numba counts references to an array with atomic increments and decrements each time it is
    handed to an inlined helper; in the 1 kHz loop those cost more than the arithmetic. A
    borrowed view skips them, so it must not outlive the array it views: use it only on a
    kernel's own arguments, which its Python caller holds for the whole call.
    """

    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, value=args[0])
        view.meminfo = context.get_constant_null(types.MemInfoPointer(types.voidptr))
        view.parent = context.get_constant_null(types.pyobject)
        return view._getvalue()

    return array(array), codegen
