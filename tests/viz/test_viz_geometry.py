"""The geometry the scene draws: level curve, heat-map mesh, drone colours, body frames, distances."""

from __future__ import annotations

import numpy as np

from cfswarm.fields import GaussianField, QuadraticField
from cfswarm.viz.batch import body_axes, distance_to_sources
from cfswarm.viz.scene import FloorGrid, drone_colours, grid_triangles, heat_colours, level_curve_segments, sample_floor

ARENA_MIN = np.array([0.0, 0.0, 0.0])
ARENA_MAX = np.array([4.0, 3.0, 2.5])
GRAVITY = 9.81


def test_level_curve_points_lie_on_the_level():
    field = GaussianField(center=np.array([2.0, 1.5]), weights=np.array([0.5, 1.0]), amplitude=2.0)
    grid = sample_floor(field, ARENA_MIN, ARENA_MAX, 0.0)
    segments = level_curve_segments(grid, 1.0)
    values = field.value(segments.reshape(-1, 3))
    assert segments.shape[0] > 20
    assert np.max(np.abs(values - 1.0)) < 0.01


def test_level_curve_of_the_flight_field_is_its_ellipse():
    field = QuadraticField(center=np.array([2.0, 1.5]), weights=np.array([1.0, 2.0]))
    segments = level_curve_segments(sample_floor(field, ARENA_MIN, ARENA_MAX, 0.0), 1.0).reshape(-1, 3)
    angle = np.arctan2(np.sqrt(2.0) * (segments[:, 1] - 1.5), segments[:, 0] - 2.0)
    assert np.histogram(angle, bins=8, range=(-np.pi, np.pi))[0].min() > 0  # closed all round the source


def test_a_level_outside_the_field_has_no_curve():
    field = QuadraticField(center=np.array([2.0, 1.5]), weights=np.array([1.0, 2.0]))
    assert level_curve_segments(sample_floor(field, ARENA_MIN, ARENA_MAX, 0.0), -1.0).shape == (0, 2, 3)


def test_a_saddle_cell_cuts_off_the_two_corners_its_centre_does_not_join():
    values = np.array([[2.0, 0.0], [0.0, 2.0]])  # corners 00 and 11 high, their mean (the centre) too
    grid = FloorGrid(np.array([0.0, 1.0]), np.array([0.0, 1.0]), 0.0, values, np.zeros((2, 2, 3)))
    segments = {frozenset(map(tuple, np.round(s[:, :2], 9).tolist())) for s in level_curve_segments(grid, 1.0)}
    assert segments == {frozenset({(0.5, 0.0), (1.0, 0.5)}), frozenset({(0.5, 1.0), (0.0, 0.5)})}


def test_heat_map_mesh_covers_the_floor_with_two_triangles_per_cell():
    triangles = grid_triangles(5, 4)
    assert triangles.shape == (2 * 4 * 3, 3)
    assert set(np.unique(triangles)) == set(range(20))


def test_heat_colours_run_from_low_to_high():
    colours = heat_colours(np.array([0.0, 0.5, 1.0])).astype(int)
    assert colours[0].sum() < colours[1].sum() < colours[2].sum()


def test_every_drone_of_a_large_swarm_gets_a_distinct_colour():
    colours = drone_colours(30)
    assert colours.shape == (30, 3) and len({tuple(c) for c in colours}) == 30


def test_hovering_drone_body_frame_is_the_world_frame():
    axes = body_axes(np.zeros((2, 3)), GRAVITY)
    assert np.allclose(axes, np.broadcast_to(np.eye(3), (2, 3, 3)))


def test_accelerating_drone_tilts_its_thrust_axis_along_the_acceleration():
    axes = body_axes(np.array([[GRAVITY, 0.0, 0.0]]), GRAVITY)[0]
    assert np.allclose(axes[2], [np.sqrt(0.5), 0.0, np.sqrt(0.5)])
    assert np.allclose(axes @ axes.T, np.eye(3))  # orthonormal
    assert np.isclose(np.linalg.det(axes), 1.0)  # right-handed


def test_planar_sources_are_measured_horizontally():
    positions = np.array([[[2.0, 1.5, 0.5], [3.0, 1.5, 0.5]]])
    assert np.allclose(distance_to_sources(positions, np.array([[2.0, 1.5]])), [[0.0, 1.0]])


def test_spatial_sources_are_measured_in_3d_to_the_nearest_one():
    positions = np.array([[0.0, 0.0, 1.0]])
    sources = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.5]])
    assert np.allclose(distance_to_sources(positions, sources), [0.5])
