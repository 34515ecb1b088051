"""The static part of the swarm scene: drone colours, the field's floor heat map and its level curve Psi = Psi_ref,
and for a field that varies with height its level surface as stacked contour rings and a vertical heat-map slice."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

HEATMAP_CELL_M = 0.05  # floor grid spacing of the heat map and the level curve
SURFACE_RING_SPACING_M = 0.1  # height between two contour rings of a level surface: a wire cage that hides no drone
HEIGHT_VARIATION = 1e-9  # relative change of the field from floor to ceiling above which it is drawn in 3-D
GOLDEN_RATIO_CONJUGATE = (5.0**0.5 - 1.0) / 2.0  # hue step that keeps successive drone colours far apart
# Colour stops (value in 0..1 -> sRGB) of the heat map: dark blue (low) through teal and green to yellow (high).
HEATMAP_STOPS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
HEATMAP_RGB = np.array(
    [[40, 20, 90], [40, 90, 140], [30, 150, 135], [110, 200, 80], [250, 230, 40]], dtype=float
)


class FieldLike(Protocol):
    """What the scene needs of a scalar field: values (M,) and gradients (M, 3) at points q (M, 3)."""

    def value(self, q: np.ndarray) -> np.ndarray: ...

    def gradient(self, q: np.ndarray) -> np.ndarray: ...


def drone_colours(n_agents: int) -> np.ndarray:
    """One distinct sRGB colour per drone (N, 3) uint8, the same for a drone in every view and run.

    Hues advance by the golden ratio so neighbours in index get far-apart colours for any N.
    """
    hues = (np.arange(n_agents) * GOLDEN_RATIO_CONJUGATE) % 1.0
    saturation, value = 0.75, 0.95
    sector = np.floor(hues * 6.0).astype(int) % 6
    frac = hues * 6.0 - np.floor(hues * 6.0)
    p = np.full(n_agents, value * (1.0 - saturation))
    q = value * (1.0 - frac * saturation)
    t = value * (1.0 - (1.0 - frac) * saturation)
    v = np.full(n_agents, value)
    red = np.choose(sector, [v, q, p, p, t, v])
    green = np.choose(sector, [t, v, v, q, p, p])
    blue = np.choose(sector, [p, p, t, v, v, q])
    return np.round(np.stack([red, green, blue], axis=-1) * 255).astype(np.uint8)


def heat_colours(values: np.ndarray) -> np.ndarray:
    """Map field values (M,) onto the heat-map colours (M, 3) uint8, low to high over their own range."""
    low, high = float(np.min(values)), float(np.max(values))
    scaled = (values - low) / (high - low) if high > low else np.zeros_like(values)
    channels = [np.interp(scaled, HEATMAP_STOPS, HEATMAP_RGB[:, c]) for c in range(3)]
    return np.round(np.stack(channels, axis=-1)).astype(np.uint8)


@dataclass(frozen=True)
class FloorGrid:
    """The field sampled on the arena floor: xs (nx,), ys (ny,), values (ny, nx) at height z."""

    xs: np.ndarray
    ys: np.ndarray
    z: float
    values: np.ndarray
    gradients: np.ndarray  # (ny, nx, 3)

    @property
    def vertices(self) -> np.ndarray:
        """Grid vertices (ny * nx, 3), row-major in y then x."""
        gx, gy = np.meshgrid(self.xs, self.ys)
        return np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, self.z)], axis=-1)


def sample_floor(field: FieldLike, arena_min: np.ndarray, arena_max: np.ndarray, z: float) -> FloorGrid:
    """Evaluate the field's value and gradient on a HEATMAP_CELL_M grid over the arena floor at height z."""
    nx = max(2, int(np.ceil((arena_max[0] - arena_min[0]) / HEATMAP_CELL_M)) + 1)
    ny = max(2, int(np.ceil((arena_max[1] - arena_min[1]) / HEATMAP_CELL_M)) + 1)
    xs = np.linspace(arena_min[0], arena_max[0], nx)
    ys = np.linspace(arena_min[1], arena_max[1], ny)
    gx, gy = np.meshgrid(xs, ys)
    q = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)], axis=-1)  # (ny * nx, 3)
    values = np.asarray(field.value(q), dtype=float).reshape(ny, nx)
    gradients = np.asarray(field.gradient(q), dtype=float).reshape(ny, nx, 3)
    return FloorGrid(xs, ys, z, values, gradients)


def grid_triangles(nx: int, ny: int) -> np.ndarray:
    """Triangle vertex indices (2 (ny-1)(nx-1), 3) that tile a row-major ny x nx vertex grid."""
    j, i = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1))
    v00 = (i * nx + j).ravel()
    v10 = v00 + 1
    v01 = v00 + nx
    v11 = v01 + 1
    return np.concatenate([np.stack([v00, v10, v11], -1), np.stack([v00, v11, v01], -1)]).astype(np.uint32)


def level_curve_segments(grid: FloorGrid, level: float) -> np.ndarray:
    """Line segments (S, 2, 3) of the contour values == level on the floor grid (marching squares).

    Each grid cell whose corners straddle the level contributes one segment between the two
    crossed edges (linear interpolation along each edge); a saddle cell (all four edges crossed)
    contributes two, paired by the sign of the cell-centre average so the curve never crosses itself.
    """
    v = grid.values - level
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    corners_v = (v[:-1, :-1], v[:-1, 1:], v[1:, 1:], v[1:, :-1])  # 00, 10, 11, 01 (x right, y up)
    corners_x = (gx[:-1, :-1], gx[:-1, 1:], gx[1:, 1:], gx[1:, :-1])
    corners_y = (gy[:-1, :-1], gy[:-1, 1:], gy[1:, 1:], gy[1:, :-1])
    edges = ((0, 1), (1, 2), (3, 2), (0, 3))  # bottom, right, top, left
    crossing, points = [], []
    for a, b in edges:  # four edges of every cell at once
        va, vb = corners_v[a], corners_v[b]
        crossed = (va >= 0) != (vb >= 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(crossed, va / (va - vb), 0.0)
        px = corners_x[a] + s * (corners_x[b] - corners_x[a])
        py = corners_y[a] + s * (corners_y[b] - corners_y[a])
        crossing.append(crossed)
        points.append(np.stack([px, py], axis=-1))
    crossing_arr = np.stack(crossing, axis=-1)  # (ny-1, nx-1, 4)
    points_arr = np.stack(points, axis=-2)  # (ny-1, nx-1, 4, 2)
    count = crossing_arr.sum(axis=-1)

    two = count == 2
    order = np.argsort(~crossing_arr[two], axis=-1, kind="stable")[:, :2]  # the two crossed edges
    pts_two = points_arr[two]
    rows = np.arange(pts_two.shape[0])
    segments = [np.stack([pts_two[rows, order[:, 0]], pts_two[rows, order[:, 1]]], axis=1)]

    four = count == 4
    pts_four = points_arr[four]
    centre = sum(c[four] for c in corners_v) / 4.0
    joined = (centre >= 0) == (corners_v[0][four] >= 0)  # corners 00 and 11 connected through the centre
    first = np.where(joined[:, None], [0, 1], [0, 3])  # cut off corner 10, else corner 00
    second = np.where(joined[:, None], [3, 2], [1, 2])  # cut off corner 01, else corner 11
    rows = np.arange(pts_four.shape[0])
    for pair in (first, second):
        segments.append(np.stack([pts_four[rows, pair[:, 0]], pts_four[rows, pair[:, 1]]], axis=1))

    flat = np.concatenate(segments, axis=0)  # (S, 2, 2)
    return np.concatenate([flat, np.full(flat.shape[:2] + (1,), grid.z)], axis=-1)


def varies_with_height(field: FieldLike, arena_min: np.ndarray, arena_max: np.ndarray) -> bool:
    """Whether the field changes over the arena's height (a 3-D field), so one floor map cannot show it.

    Compared at the floor, a third of the way up and the ceiling: a field symmetric about some height
    (a source halfway up) is equal at two of them, never at all three.
    """
    heights = arena_min[2] + np.array([0.0, 1.0 / 3.0, 1.0]) * (arena_max[2] - arena_min[2])
    values = np.stack([sample_floor(field, arena_min, arena_max, float(z)).values for z in heights])  # (3, ny, nx)
    scale = max(float(np.max(np.abs(values))), 1e-300)
    return float(np.max(np.abs(values - values[0]))) > HEIGHT_VARIATION * scale


def level_surface_rings(field: FieldLike, arena_min: np.ndarray, arena_max: np.ndarray, level: float) -> np.ndarray:
    """Segments (S, 2, 3) of the level surface Psi = level inside the arena, cut by horizontal planes every
    SURFACE_RING_SPACING_M: the isosurface drawn as the stack of its contour rings (marching squares per plane)."""
    heights = np.arange(arena_min[2] + SURFACE_RING_SPACING_M / 2, arena_max[2], SURFACE_RING_SPACING_M)
    rings = [level_curve_segments(sample_floor(field, arena_min, arena_max, float(z)), level) for z in heights]
    return np.concatenate(rings + [np.zeros((0, 2, 3))], axis=0)


@dataclass(frozen=True)
class VerticalSlice:
    """The field sampled on the vertical plane y = const across the arena: xs (nx,), zs (nz,), values (nz, nx)."""

    xs: np.ndarray
    zs: np.ndarray
    y: float
    values: np.ndarray

    @property
    def vertices(self) -> np.ndarray:
        """Grid vertices (nz * nx, 3), row-major in z then x."""
        gx, gz = np.meshgrid(self.xs, self.zs)
        return np.stack([gx.ravel(), np.full(gx.size, self.y), gz.ravel()], axis=-1)


def sample_vertical_slice(field: FieldLike, arena_min: np.ndarray, arena_max: np.ndarray, y: float) -> VerticalSlice:
    """Evaluate the field on a HEATMAP_CELL_M grid over the vertical plane y across the arena, floor to ceiling."""
    nx = max(2, int(np.ceil((arena_max[0] - arena_min[0]) / HEATMAP_CELL_M)) + 1)
    nz = max(2, int(np.ceil((arena_max[2] - arena_min[2]) / HEATMAP_CELL_M)) + 1)
    grid = VerticalSlice(np.linspace(arena_min[0], arena_max[0], nx), np.linspace(arena_min[2], arena_max[2], nz), y,
                         np.zeros((nz, nx)))
    values = np.asarray(field.value(grid.vertices), dtype=float).reshape(nz, nx)
    return VerticalSlice(grid.xs, grid.zs, y, values)
