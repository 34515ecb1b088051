"""numba's njit for the project's kernels: cached on disk, no fastmath, so results are bit-identical run to run.

numba's on-disk cache checks only a kernel's own source file, not the kernels it calls in other
modules nor the module constants it freezes in. So every package keeps its machine code in a
directory keyed by a hash of every Python file of the package and of the packages it takes
constants from (`Compiler`): editing or adding any module recompiles the package instead of
silently running stale code, and no list of kernel modules is kept by hand. This module is
shared infrastructure: the simulator compiles its kernels with it too.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Sequence
from functools import cached_property
from pathlib import Path

try:
    import numba
except ImportError as exc:
    raise ImportError(
        "cfswarm compiles the flocking tick's pair kernels and the simulator's loop with numba, which is not "
        "installed; run `pip install numba`"
    ) from exc


class Compiler:
    """The project's njit options for one package, cached under <package>/__pycache__/<name>-numba-<source key>.

    The key hashes every .py file under package_dir (subpackages included) and under each of
    `depends_on` (package directories or single files whose constants the kernels read). A
    read-only install caches under ~/.cache/cfswarm instead.
    """

    def __init__(self, package_dir: Path, depends_on: Sequence[Path] = ()):
        self.package_dir = Path(package_dir)
        self.depends_on = tuple(Path(path) for path in depends_on)

    def sources(self) -> list[Path]:
        """Every Python file the key covers, in a fixed order."""
        files = set()
        for root in (self.package_dir, *self.depends_on):
            files.update(root.rglob("*.py") if root.is_dir() else [root])
        return sorted(path.resolve() for path in files)

    @cached_property
    def cache_dir(self) -> Path:
        """Where this package's machine code lives: computed at the first compile, so importing compiles nothing."""
        digest = hashlib.sha256()
        top = self.package_dir.resolve().parent
        for path in self.sources():
            name = path.relative_to(top) if path.is_relative_to(top) else path
            digest.update(str(name).encode() + b"\0" + path.read_bytes() + b"\0")
        return _cache_root(self.package_dir) / f"{self.package_dir.name}-numba-{digest.hexdigest()[:16]}"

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


_COMPILER = Compiler(Path(__file__).resolve().parent)
kernel = _COMPILER.kernel
inlined_kernel = _COMPILER.inlined_kernel
