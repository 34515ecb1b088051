"""What a transport of sampled-controller agents (the unicycles, the AUVs) hands its compiled kernel per agent."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class SampledAgents(NamedTuple):
    """Per agent: mode (N,) int, time of the last setpoint (N,) s, streaming period (N,) s, the streamed references
    (N, 3) position, velocity, acceleration, and the reported position (N, 3) and velocity (N, 3)."""

    mode: np.ndarray
    last_setpoint: np.ndarray
    stream_period: np.ndarray
    reference_position: np.ndarray
    reference_velocity: np.ndarray
    reference_acceleration: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
