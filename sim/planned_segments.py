"""The high-level planner's segments as compiled kernels read them: the record and its evaluation, per agent and axis.

Shared by the unicycle's and the AUV's kernels, which both carry an agent along the commander's
takeoff and landing plan (sim.control_stack.planner.Segments holds the same arrays).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim.jit import inlined_kernel


class PlannedSegments(NamedTuple):
    """The high-level planner's current segment per agent (sim.control_stack.planner.Segments' arrays):
    coefficients (N, 4, 8) in normalised time, start time t0 (N,) s, duration (N,) s."""

    coefficients: np.ndarray
    t0: np.ndarray
    duration: np.ndarray


@inlined_kernel
def segment_powers(plan, i, t, powers):
    """powers (8,) := s^k of agent i's normalised time s on its planned segment at time t (s held in [0, 1])."""
    s = min(max((t - plan.t0[i]) / plan.duration[i], 0.0), 1.0)
    for k in range(8):
        powers[k] = s ** float(k)


@inlined_kernel
def segment_axis(plan, i, axis, t, powers):
    """(position, velocity, acceleration) of agent i's planned segment along one axis at time t, held at its end."""
    duration = plan.duration[i]
    position = velocity = acceleration = 0.0
    for k in range(8):
        c = plan.coefficients[i, axis, k]
        position += c * powers[k]
        if k >= 1:
            velocity += c * (k * powers[k - 1])
        if k >= 2:
            acceleration += c * (k * (k - 1) * powers[k - 2])
    if t >= plan.t0[i] + duration:
        return position, 0.0, 0.0
    return position, velocity / duration, acceleration / duration**2
