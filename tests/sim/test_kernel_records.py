"""The compiled kernels take named records: few parameters, arrays written through the record, calls typed once."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from sim.kernel_records import FixedKernel, borrowed_record

SIM = Path(__file__).resolve().parents[2] / "sim"
MAX_PARAMETERS = 12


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


def test_no_function_in_sim_takes_more_than_twelve_parameters():
    crowded = []
    for path in sorted(SIM.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                count = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)
                if count > MAX_PARAMETERS:
                    crowded.append(f"{path.relative_to(SIM.parent)}:{node.lineno} {node.name} ({count})")
    assert not crowded


def test_a_fixed_kernel_writes_through_its_records_as_the_kernel_does():
    direct = _Axis(np.zeros(4), np.zeros(4), _Gains(2.0, 0.5))
    fixed = _Axis(np.zeros(4), np.zeros(4), _Gains(2.0, 0.5))
    settle = FixedKernel(_settle)
    for target, lo, hi in ((1.0, 0, 4), (1.0, 1, 3), (-2.0, 0, 2)):
        assert settle(fixed, target, lo, hi) == _settle(direct, target, lo, hi)
    assert np.array_equal(fixed.position, direct.position) and np.array_equal(fixed.velocity, direct.velocity)
    assert fixed.position[3] != fixed.position[1]  # drone 3 skipped the second call
