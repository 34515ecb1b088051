"""A field that varies with height is drawn in 3-D: its level surface as contour rings and a vertical cross-section."""

from __future__ import annotations

import numpy as np

from cfswarm.fields import QuadraticField
from cfswarm.viz import paths
from cfswarm.viz.flight_view import RerunViz
from cfswarm.viz.scene import SURFACE_RING_SPACING_M, level_surface_rings, sample_vertical_slice, varies_with_height
from rrd_contents import read_recording
from synthetic_flight import ARENA_MAX, ARENA_MIN, log_flight, synthetic_ticks, viz_arguments

SPHERE_CENTRE = np.array([2.0, 1.5, 1.25])
SPHERE = QuadraticField(center=SPHERE_CENTRE, weights=np.ones(3))  # level-tracking-3d's field
RADIUS_M = 0.8  # of its level surface Psi = 0.64


def test_the_rings_of_a_level_surface_lie_on_it_and_span_it_from_pole_to_pole():
    rings = level_surface_rings(SPHERE, ARENA_MIN, ARENA_MAX, RADIUS_M**2).reshape(-1, 3)
    distance = np.linalg.norm(rings - SPHERE_CENTRE, axis=1)
    assert np.max(np.abs(distance - RADIUS_M)) < 0.01  # on the sphere, to the grid's interpolation
    heights = np.unique(np.round(rings[:, 2], 6))
    assert heights.min() < SPHERE_CENTRE[2] - RADIUS_M + SURFACE_RING_SPACING_M
    assert heights.max() > SPHERE_CENTRE[2] + RADIUS_M - SURFACE_RING_SPACING_M
    assert np.allclose(np.diff(heights), SURFACE_RING_SPACING_M)


def test_a_level_outside_the_arena_has_no_rings():
    assert level_surface_rings(SPHERE, ARENA_MIN, ARENA_MAX, -1.0).shape == (0, 2, 3)


def test_only_a_field_that_changes_with_height_counts_as_3d():
    planar = QuadraticField(center=np.array([2.0, 1.5]), weights=np.array([1.0, 2.0]))
    assert not varies_with_height(planar, ARENA_MIN, ARENA_MAX)
    assert varies_with_height(SPHERE, ARENA_MIN, ARENA_MAX)


def test_the_vertical_slice_holds_the_field_of_its_plane():
    plane = sample_vertical_slice(SPHERE, ARENA_MIN, ARENA_MAX, 1.5)
    assert plane.values.shape == (plane.zs.size, plane.xs.size)
    assert np.allclose(plane.values.ravel(), SPHERE.value(plane.vertices))
    assert plane.zs[0] == ARENA_MIN[2] and plane.zs[-1] == ARENA_MAX[2]


def _record(tmp_path, field):
    ticks = list(synthetic_ticks(3, 20, np.random.default_rng(3)))
    arguments = viz_arguments(3, psi_ref=RADIUS_M**2) | {"field": field, "sources": SPHERE_CENTRE[None]}
    with RerunViz(str(tmp_path / "flight.rrd"), **arguments) as viz:
        log_flight(viz, ticks)
    return read_recording(tmp_path / "flight.rrd")


def test_a_3d_field_is_drawn_as_its_level_surface_and_a_cross_section_on_the_far_wall(tmp_path):
    contents = _record(tmp_path, SPHERE)
    strips = contents[paths.FIELD_LEVEL_SURFACE].static["LineStrips3D:strips"]
    assert len(strips) > 100
    wall = np.array(contents[paths.FIELD_SLICE].static["Mesh3D:vertex_positions"])
    assert np.allclose(wall[:, 1], ARENA_MAX[1], atol=0.01)  # hides no drone in the arena
    assert paths.FIELD_HEATMAP in contents  # the floor map stays


def test_a_planar_field_keeps_the_floor_view_only(tmp_path):
    contents = _record(tmp_path, QuadraticField(center=np.array([2.0, 1.5]), weights=np.array([1.0, 2.0])))
    assert paths.FIELD_LEVEL_SURFACE not in contents and paths.FIELD_SLICE not in contents
    assert paths.FIELD_LEVEL_CURVE in contents
