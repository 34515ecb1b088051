"""numba's njit for the project's kernels: cached on disk, no fastmath, so results are bit-identical run to run.

numba's on-disk cache checks only a kernel's own source file, not the kernels it calls in other
modules nor the module constants it freezes in. So every package keeps its machine code in a
directory keyed by a hash of all its kernel modules (`Compiler`): editing any of them recompiles
the package instead of silently running stale code, and a kernel may call kernels of any module
of its own package.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Sequence
from pathlib import Path

try:
    import numba
except ImportError as exc:
    raise ImportError(
        "cfswarm compiles the flocking tick's pair kernels and the simulator's loop with numba, which is not "
        "installed; run `pip install numba`"
    ) from exc


class Compiler:
    """The project's njit options for one package, cached under <package>/__pycache__/numba-<hash of `sources`>.

    A read-only install caches under ~/.cache/cfswarm instead.
    """

    def __init__(self, package_dir: Path, sources: Sequence[Path]):
        digest = hashlib.sha256(b"".join(Path(path).read_bytes() for path in sources)).hexdigest()[:16]
        self.cache_dir = _cache_root(package_dir) / f"{package_dir.name}-numba-{digest}"

    def kernel(self, function: Callable) -> Callable:
        """Compile `function` to machine code (no Python objects inside), cached across runs."""
        return self._compile(function, "never")

    def inlined_kernel(self, function: Callable) -> Callable:
        """A small kernel that numba inlines into its callers."""
        return self._compile(function, "always")

    def _compile(self, function: Callable, inline: str) -> Callable:
        """njit with this package's cache directory; numba reads it once, when caching is enabled at decoration."""
        previous = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = str(self.cache_dir)
        try:
            return numba.njit(cache=True, fastmath=False, nogil=True, inline=inline)(function)
        finally:
            numba.config.CACHE_DIR = previous


def _cache_root(package_dir: Path) -> Path:
    """package_dir/__pycache__ when writable (a source checkout), else the user's cache directory."""
    local = package_dir / "__pycache__"
    try:
        local.mkdir(exist_ok=True)
    except OSError:
        return Path.home() / ".cache" / "cfswarm"
    return local if os.access(local, os.W_OK) else Path.home() / ".cache" / "cfswarm"


_HERE = Path(__file__).resolve().parent
KERNEL_MODULES = (
    "jit.py", "fields.py", "flocking.py", "graph.py", "estimation.py", "navigation.py", "flocking_filter.py",
)
_COMPILER = Compiler(_HERE, [_HERE / name for name in KERNEL_MODULES])
kernel = _COMPILER.kernel
inlined_kernel = _COMPILER.inlined_kernel
