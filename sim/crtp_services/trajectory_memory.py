"""The high-level commander's trajectory memory (4096 bytes per drone) and its trajectory descriptions.

cflib's TrajectoryMemory uploads pieces into the memory and `define_trajectory` names a slice
of it; `start_trajectory` then decodes that slice. A poly4d piece is 8 float32 coefficients
each for x, y, z and yaw (ascending powers of t in seconds), then its duration.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

TRAJECTORY_MEMORY_SIZE = 4096  # crtp_commander_high_level.c
NUM_TRAJECTORY_DEFINITIONS = 31
LOCATION_MEM = 1
TYPE_POLY4D = 0
TYPE_POLY4D_COMPRESSED = 1
POLY4D_PIECE = struct.Struct("<32ff")  # 132 bytes


@dataclass(frozen=True)
class TrajectoryDescription:
    """Where trajectory `id` lives: memory location, type, byte offset and number of pieces."""

    location: int
    kind: int
    offset: int
    n_pieces: int


class TrajectoryMemory:
    """Memory images and the 31 descriptions of every drone, as the firmware keeps them (zeroed at boot)."""

    def __init__(self, n_drones: int):
        self.n_drones = n_drones
        self.images = [bytearray(TRAJECTORY_MEMORY_SIZE) for _ in range(n_drones)]
        self.descriptions: list[dict[int, TrajectoryDescription]] = [{} for _ in range(n_drones)]

    def poly4d(self, drone: int, trajectory_id: int) -> tuple[np.ndarray, np.ndarray] | None:
        """(coefficients (P, 4, 8), durations (P,)) of a defined poly4d trajectory in memory, or None.

        None when the id was never defined as a poly4d trajectory in memory, has no pieces, or
        its pieces run past the end of the memory (the firmware would read beyond its buffer).
        """
        description = self.descriptions[drone].get(trajectory_id)
        if description is None or description.location != LOCATION_MEM or description.kind != TYPE_POLY4D:
            return None
        end = description.offset + description.n_pieces * POLY4D_PIECE.size
        if description.n_pieces == 0 or end > TRAJECTORY_MEMORY_SIZE:
            return None
        raw = np.frombuffer(bytes(self.images[drone][description.offset:end]), dtype="<f4")
        pieces = raw.reshape(description.n_pieces, 33).astype(float)
        return pieces[:, :32].reshape(-1, 4, 8), pieces[:, 32]
