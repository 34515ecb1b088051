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
    when none is free. Drones of unknown position keep their (NaN) spot.

    A spot is free when it lies clearance_m from every spot taken and the straight move to it at the drone's
    height passes clearance_m from every other drone within clearance_m of that height: from the moves already
    planned and from where the others are. The drones move at once, so two whose moves crossed could meet
    (Mission I, seed 1029: 0.05 m); when no spot keeps the paths apart, the one that keeps them farthest.
    """
    spots = positions[:, :2].copy()
    known = np.all(np.isfinite(positions), axis=1)
    taken = np.empty((0, 2))
    offsets = (RINGS[:, None, None] * clearance_m * np.stack([np.cos(BEARINGS), np.sin(BEARINGS)], -1)[None]).reshape(-1, 2)
    for wave in waves:
        for i in np.flatnonzero(wave & known):  # once, at landing: not a control tick
            if taken.shape[0] and np.linalg.norm(taken - spots[i], axis=1).min() < clearance_m:
                candidates = spots[i] + offsets
                inside = np.all((candidates >= low) & (candidates <= high), axis=1)
                gaps = np.linalg.norm(candidates[:, None] - taken[None], axis=-1).min(axis=1)
                usable = np.flatnonzero(inside & (gaps >= clearance_m))
                if usable.size:
                    paths = path_clearance(positions[i], candidates[usable], positions, spots, known, i, clearance_m)
                    clear = np.flatnonzero(paths >= clearance_m)
                    spots[i] = candidates[usable[clear[0]] if clear.size else usable[np.argmax(paths)]]
            taken = np.vstack([taken, spots[i]])
    return spots


def path_clearance(start: np.ndarray, ends: np.ndarray, positions: np.ndarray, spots: np.ndarray, known: np.ndarray,
                   mover: int, clearance_m: float) -> np.ndarray:
    """(C,) how close the horizontal moves from start (3,) to each of ends (C, 2) come to the others' moves, from
    positions (N, 3) to spots (N, 2) (a drone not moving: its point), of the known drones within clearance_m of
    its height; inf when none is."""
    near = known & (np.abs(positions[:, 2] - start[2]) < clearance_m)
    near[mover] = False
    if not near.any():
        return np.full(ends.shape[0], np.inf)
    a, b = positions[near, :2], spots[near]  # (M, 2) the others' moves
    return segment_distances(np.broadcast_to(start[:2], ends.shape)[:, None], ends[:, None], a[None], b[None]).min(axis=1)


def segment_distances(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Distances between planar segments p0-p1 and q0-q1 (broadcast (..., 2)): 0 where they cross, else the
    nearest of each one's ends to the other."""
    def to_segment(point, a, b):
        ab = b - a
        length = np.einsum("...k,...k->...", ab, ab)
        t = np.clip(np.einsum("...k,...k->...", point - a, ab) / np.where(length > 0.0, length, 1.0), 0.0, 1.0)
        return np.linalg.norm(point - (a + t[..., None] * ab), axis=-1)

    def side(a, b, c):
        return np.sign((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0]))

    crossing = (side(p0, p1, q0) * side(p0, p1, q1) < 0) & (side(q0, q1, p0) * side(q0, q1, p1) < 0)
    ends = np.minimum(np.minimum(to_segment(p0, q0, q1), to_segment(p1, q0, q1)),
                      np.minimum(to_segment(q0, p0, p1), to_segment(q1, p0, p1)))
    return np.where(crossing, 0.0, ends)
