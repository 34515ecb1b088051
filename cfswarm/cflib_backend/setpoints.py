"""Full-state setpoints for the generic commander (CRTP 7/0 type 6), encoded for all drones at once."""

from __future__ import annotations

import numpy as np

from cfswarm.setpoint_wire import wire_steps_into
from cfswarm.swarm_state import References

TYPE_FULL_STATE = 6

FULL_STATE_DTYPE = np.dtype(
    [
        ("type", "u1"),
        ("position_mm", "<i2", 3),
        ("velocity_mm_s", "<i2", 3),
        ("acceleration_mm_s2", "<i2", 3),
        ("quaternion", "<u4"),
        ("rates_mrad_s", "<i2", 3),
    ]
)  # 29 bytes: the type byte and the firmware's 28-byte packed struct


def compress_yaw_quaternions(yaw_rad: np.ndarray) -> np.ndarray:
    """(N,) yaw angles -> (N,) uint32 quaternions [0, 0, sin(yaw/2), cos(yaw/2)] in quatcompress.h format.

    Bits 31..30 name the largest component (z or w here); each other component takes 10 bits,
    MSB first in ascending index: a sign bit relative to the largest, then round(511 sqrt(2) |q_i|).
    """
    half = 0.5 * np.asarray(yaw_rad, dtype=float)
    q = np.stack([np.zeros_like(half), np.zeros_like(half), np.sin(half), np.cos(half)], axis=1)
    largest = np.argmax(np.abs(q), axis=1)
    largest_negative = q[np.arange(q.shape[0]), largest] < 0
    packed = largest.astype(np.uint64)
    for index in range(4):
        negative = ((q[:, index] < 0) ^ largest_negative).astype(np.uint64)
        magnitude = np.minimum(np.rint(511.0 * np.sqrt(2.0) * np.abs(q[:, index])), 511).astype(np.uint64)
        field = (negative << np.uint64(9)) | magnitude
        packed = np.where(largest != index, (packed << np.uint64(10)) | field, packed)
    return packed.astype(np.uint32)


def _steps(values: np.ndarray) -> np.ndarray:
    steps = np.empty((values.shape[0], 3), dtype=np.int16)
    wire_steps_into(np.ascontiguousarray(values, dtype=float), steps)
    return steps


def encode_full_state(references: References, yaw_rad: np.ndarray | None = None) -> list[bytes]:
    """One 29-byte generic-commander payload per drone: position mm, velocity mm/s, acceleration mm/s^2, yaw.

    Values are truncated as cflib truncates them (cfswarm.setpoint_wire) and saturate beyond the int16
    range (more than 32 m is outside any arena); body rates are 0.
    """
    n = references.n_agents
    records = np.zeros(n, dtype=FULL_STATE_DTYPE)
    records["type"] = TYPE_FULL_STATE
    records["position_mm"] = _steps(references.position)
    records["velocity_mm_s"] = _steps(references.velocity)
    records["acceleration_mm_s2"] = _steps(references.acceleration)
    records["quaternion"] = compress_yaw_quaternions(np.zeros(n) if yaw_rad is None else yaw_rad)
    raw = records.tobytes()
    width = FULL_STATE_DTYPE.itemsize
    return [raw[i * width:(i + 1) * width] for i in range(n)]
