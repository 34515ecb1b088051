"""The order in which a 3-D flock lands, and where: a drone comes down only once no flying drone below it is in its
way, and not onto a spot where another has landed.

Every drone lands straight down (the high-level commander's land keeps its x, y). In a planar flock
that is safe; in a 3-D one (level tracking on a sphere, Missions I-III) a drone above another would
descend into it, or into its downwash, and then onto it on the floor. So the swarm lands in waves,
the lowest first, and a drone of a later wave first moves, at its own height, to a free spot.
"""

from __future__ import annotations

import numpy as np

LANDING_CLEARANCE_M = 0.5  # horizontally: a Crazyflie's downwash spreads to about its own spacing below it
LAYER_M = 0.2  # lower by more than this counts as below; a planar flock's height jitter does not


def landing_waves(positions: np.ndarray, flying: np.ndarray, clearance_m: float = LANDING_CLEARANCE_M,
                  layer_m: float = LAYER_M) -> list[np.ndarray]:
    """Masks (N,) of the flying drones to land one wave after another, positions (N, 3) their estimates (NaN: unknown).

    A wave holds every remaining drone with no remaining drone more than layer_m below it within
    clearance_m horizontally; a drone of unknown position lands in the first wave (it may be lost).
    One wave (all at once) for a planar flock.
    """
    remaining = flying.copy()
    known = np.all(np.isfinite(positions), axis=1)
    waves = []
    while remaining.any():
        offsets = positions[None, :, :2] - positions[:, None, :2]  # (N, N, 2) from i to j
        near = np.hypot(offsets[..., 0], offsets[..., 1]) < clearance_m
        lower = positions[None, :, 2] < positions[:, None, 2] - layer_m  # j lower than i
        blocked = np.any(near & lower & (remaining & known)[None, :], axis=1) & known
        wave = remaining & ~blocked
        waves.append(wave)
        remaining = remaining & ~wave
    return waves


RINGS = np.array([1.0, 1.5, 2.0, 3.0])  # candidate spots at these multiples of the clearance round a drone
BEARINGS = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)


def landing_spots(positions: np.ndarray, waves: list[np.ndarray], low: np.ndarray, high: np.ndarray,
                  clearance_m: float = LANDING_CLEARANCE_M) -> np.ndarray:
    """(N, 2) where each drone touches down: under it, unless a drone of an earlier wave (or one before it in its own)
    lands within clearance_m, then the nearest free spot on rings round it inside [low, high] (x, y); under it
    when none is free. Drones of unknown position keep their (NaN) spot."""
    spots = positions[:, :2].copy()
    taken = np.empty((0, 2))
    offsets = (RINGS[:, None, None] * clearance_m * np.stack([np.cos(BEARINGS), np.sin(BEARINGS)], -1)[None]).reshape(-1, 2)
    for wave in waves:
        for i in np.flatnonzero(wave & np.all(np.isfinite(spots), axis=1)):  # once, at landing: not a control tick
            if taken.shape[0] and np.linalg.norm(taken - spots[i], axis=1).min() < clearance_m:
                candidates = spots[i] + offsets
                inside = np.all((candidates >= low) & (candidates <= high), axis=1)
                gaps = np.linalg.norm(candidates[:, None] - taken[None], axis=-1).min(axis=1)
                free = np.flatnonzero(inside & (gaps >= clearance_m))
                if free.size:
                    spots[i] = candidates[free[0]]  # rings run outwards: the first free one is the nearest ring
            taken = np.vstack([taken, spots[i]])
    return spots
