"""Random numbers drawn ahead in blocks from the simulation's Generator, for the compiled kernels to consume in order.

A numpy Generator passed into a numba kernel costs tens of microseconds per call to unbox, and a
draw per measurement from Python costs more; so uniform [0, 1) and standard-normal numbers are
drawn in large blocks and the kernels take them one by one through a cursor. Uniforms and normals
come from two streams spawned from the one seeded Generator, so each kind is its stream in order
whenever and in whatever sizes its blocks are drawn: a seed replays bit for bit, and stepping the
simulation in 1 s or 4 ms calls gives the same numbers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim.jit import inlined_kernel

UNIFORM = 0  # cursor slot: next unused uniform
NORMAL = 1  # cursor slot: next unused normal
MIN_BLOCK = 1 << 15


class Pool(NamedTuple):
    """The pool as the kernels take it: uniforms (U,), normals (G,) and the cursor (2,) of the next unused of each."""

    uniform: np.ndarray
    normal: np.ndarray
    cursor: np.ndarray


class RandomPool:
    """Unused uniforms (U,) and standard normals (G,) from streams spawned from rng, and the cursor (2,) of the next
    unused one of each."""

    def __init__(self, rng: np.random.Generator):
        self._uniform_stream, self._normal_stream = rng.spawn(2)
        self.uniform = np.empty(0)
        self.normal = np.empty(0)
        self.cursor = np.zeros(2, dtype=np.int64)

    @property
    def record(self) -> Pool:
        """The pool's current arrays (a refill may replace them)."""
        return Pool(self.uniform, self.normal, self.cursor)

    def reserve(self, uniforms: int, normals: int) -> None:
        """Make at least `uniforms` and `normals` unused numbers available (refilling keeps the unused ones first)."""
        if self.uniform.size - self.cursor[UNIFORM] < uniforms:
            self.uniform = self._refill(self.uniform, int(self.cursor[UNIFORM]), uniforms, self._uniform_stream.random)
            self.cursor[UNIFORM] = 0
        if self.normal.size - self.cursor[NORMAL] < normals:
            self.normal = self._refill(self.normal, int(self.cursor[NORMAL]), normals, self._normal_stream.standard_normal)
            self.cursor[NORMAL] = 0

    @staticmethod
    def _refill(block: np.ndarray, used: int, needed: int, draw) -> np.ndarray:
        """The unused tail of `block`, then fresh draws up to at least `needed` (and twice that ahead).

        The block is refilled in place when it is large enough, so a kernel running in another
        thread keeps the pool's arrays. The numbers handed out stay the stream in order whatever
        the block sizes.
        """
        unused = block[used:]
        size = max(MIN_BLOCK, 2 * needed, unused.size)
        fresh = block if block.size >= size else np.empty(size)
        fresh[:unused.size] = unused
        draw(out=fresh[unused.size:])
        return fresh


@inlined_kernel
def next_uniform(uniform: np.ndarray, cursor: np.ndarray) -> float:
    """The next unused uniform [0, 1) number of the pool."""
    value = uniform[cursor[UNIFORM]]
    cursor[UNIFORM] += 1
    return value


@inlined_kernel
def next_normal(normal: np.ndarray, cursor: np.ndarray) -> float:
    """The next unused standard-normal number of the pool."""
    value = normal[cursor[NORMAL]]
    cursor[NORMAL] += 1
    return value
