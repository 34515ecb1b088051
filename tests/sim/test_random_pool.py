"""The random pool: numbers drawn ahead from the simulation's Generator, consumed in order by the kernels."""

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


def _consume(pool: RandomPool, requests: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    """Reserve and take each (uniforms, normals) of requests in turn; everything taken, in order."""
    uniforms, normals = [], []
    for wanted_uniforms, wanted_normals in requests:
        pool.reserve(wanted_uniforms, wanted_normals)
        start_u, start_n = pool.cursor
        uniforms.append(pool.uniform[start_u:start_u + wanted_uniforms].copy())
        normals.append(pool.normal[start_n:start_n + wanted_normals].copy())
        pool.cursor += (wanted_uniforms, wanted_normals)
    return np.concatenate(uniforms), np.concatenate(normals)


def test_the_numbers_do_not_depend_on_when_or_in_what_sizes_the_blocks_are_drawn():
    # one pool refills its uniforms first, the other its normals first, in other sizes (as stepping
    # a swarm in 1 s or in 4 ms calls does): each kind must still be its stream in order
    early_uniforms = _consume(RandomPool(np.random.default_rng(3)), [(50_000, 10), (10, 90_000), (40_000, 40_000)])
    early_normals = _consume(RandomPool(np.random.default_rng(3)), [(10, 90_010), (90_000, 10), (10, 39_990)])
    np.testing.assert_array_equal(early_uniforms[0][:90_000], early_normals[0][:90_000])
    np.testing.assert_array_equal(early_uniforms[1][:130_000], early_normals[1][:130_000])
