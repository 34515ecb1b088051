"""The random pool: numbers drawn ahead from one Generator, consumed in order by the kernels."""

from __future__ import annotations

import numpy as np

from sim.random_pool import NORMAL, UNIFORM, RandomPool


def test_a_refill_keeps_the_unused_numbers_first_and_in_order():
    pool = RandomPool(np.random.default_rng(4))
    pool.reserve(10, 10)
    pool.cursor[:] = (pool.uniform.size - 3, pool.normal.size - 5)
    unused_uniform, unused_normal = pool.uniform[-3:].copy(), pool.normal[-5:].copy()
    wanted = pool.uniform.size
    pool.reserve(wanted, 8)
    assert pool.cursor[UNIFORM] == 0 and pool.cursor[NORMAL] == 0
    assert pool.uniform.size >= wanted and pool.normal.size >= 8
    np.testing.assert_array_equal(pool.uniform[:3], unused_uniform)
    np.testing.assert_array_equal(pool.normal[:5], unused_normal)


def test_the_same_seed_gives_the_same_numbers():
    first, second = RandomPool(np.random.default_rng(9)), RandomPool(np.random.default_rng(9))
    for pool in (first, second):
        pool.reserve(100, 100)
    np.testing.assert_array_equal(first.uniform, second.uniform)
    np.testing.assert_array_equal(first.normal, second.normal)
    assert np.all((first.uniform >= 0.0) & (first.uniform < 1.0))
