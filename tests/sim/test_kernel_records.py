"""The compiled kernels take named records: arrays written through the record, calls typed once (the parameter limit:
tests/core/test_parameter_count.py)."""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from sim.kernel_records import FixedKernel, borrowed_record


class _Gains(NamedTuple):
    kp: float
    kd: float


class _Axis(NamedTuple):
    position: np.ndarray
    velocity: np.ndarray
    gains: _Gains


@numba.njit
def _settle(axis: _Axis, target: float, lo: int, hi: int) -> float:
    axis = borrowed_record(axis)
    for i in range(lo, hi):
        axis.velocity[i] = axis.gains.kp * (target - axis.position[i]) - axis.gains.kd * axis.velocity[i]
        axis.position[i] += 0.1 * axis.velocity[i]
    return axis.position[lo:hi].sum()


def test_a_fixed_kernel_writes_through_its_records_as_the_kernel_does():
    direct = _Axis(np.zeros(4), np.zeros(4), _Gains(2.0, 0.5))
    fixed = _Axis(np.zeros(4), np.zeros(4), _Gains(2.0, 0.5))
    settle = FixedKernel(_settle)
    for target, lo, hi in ((1.0, 0, 4), (1.0, 1, 3), (-2.0, 0, 2)):
        assert settle(fixed, target, lo, hi) == _settle(direct, target, lo, hi)
    assert np.array_equal(fixed.position, direct.position) and np.array_equal(fixed.velocity, direct.velocity)
    assert fixed.position[3] != fixed.position[1]  # drone 3 skipped the second call
