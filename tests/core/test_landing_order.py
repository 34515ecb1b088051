"""A 3-D flock lands in waves, the lowest first, each drone on a spot no earlier one landed on; a planar one at once."""

import numpy as np

from cfswarm.landing_order import landing_spots, landing_waves, segment_distances

SPHERE = np.array([[2.0, 1.5, 0.45], [2.05, 1.5, 2.05], [1.2, 1.5, 1.25], [2.8, 1.5, 1.25], [2.0, 1.55, 1.25],
                   [np.nan, np.nan, np.nan]])  # the bottom, top and middle of a column, two aside, one unknown


def members(waves):
    return [np.flatnonzero(wave).tolist() for wave in waves]


def test_a_column_lands_from_the_bottom_up_and_an_unknown_drone_at_once():
    assert members(landing_waves(SPHERE, np.ones(6, dtype=bool))) == [[0, 2, 3, 5], [4], [1]]


def test_a_planar_flock_with_height_jitter_lands_in_one_wave_and_a_landed_drone_is_no_obstacle():
    planar = np.array([[0.0, 0.0, 0.5], [0.3, 0.0, 0.62], [1.0, 1.0, 0.45]])
    assert members(landing_waves(planar, np.ones(3, dtype=bool))) == [[0, 1, 2]]
    assert members(landing_waves(SPHERE, np.array([False, True, True, True, True, True]))) == [[2, 3, 4, 5], [1]]


def test_no_drone_touches_down_within_the_clearance_of_an_earlier_one_and_every_spot_stays_inside():
    waves = landing_waves(SPHERE, np.ones(6, dtype=bool))
    low, high = np.array([0.1, 0.1]), np.array([3.9, 2.9])
    spots = landing_spots(SPHERE, waves, low, high, clearance_m=0.5)
    known = spots[:5]
    gaps = np.linalg.norm(known[:, None] - known[None], axis=-1) + np.eye(5) * 1e9
    assert gaps.min() >= 0.5 - 1e-12
    assert np.all((known >= low) & (known <= high))
    np.testing.assert_array_equal(spots[[0, 2, 3]], SPHERE[[0, 2, 3], :2])  # the first wave lands where it is
    assert np.isnan(spots[5]).all()


BALL = np.array([[0.14, 0.89, 2.45], [0.0, 1.48, 1.94], [1.4, 0.02, 2.26], [0.49, 1.32, 2.36], [0.72, 1.29, 1.22],
                 [0.07, 1.43, 1.09], [1.0, 1.3, 2.09], [0.64, 0.33, 2.16]])  # eight drones at least 0.5 m apart


def test_the_moves_to_the_spots_keep_the_clearance_where_the_nearest_spots_would_cross():
    """All drones move to their spots at once: each move passes the clearance from the other drones near its height
    and their moves. Choosing each spot as the nearest free one alone, two moves here crossed (0.0 m)."""
    waves = landing_waves(BALL, np.ones(8, dtype=bool))
    spots = landing_spots(BALL, waves, np.array([-5.0, -5.0]), np.array([5.0, 5.0]), clearance_m=0.5)
    gaps = np.linalg.norm(spots[:, None] - spots[None], axis=-1) + np.eye(8) * 1e9
    assert gaps.min() >= 0.5 - 1e-12
    moves = segment_distances(BALL[:, None, :2], spots[:, None], BALL[None, :, :2], spots[None])
    level = (np.abs(BALL[:, None, 2] - BALL[None, :, 2]) < 0.5) & ~np.eye(8, dtype=bool)
    assert moves[level].min() > 0.45


def test_segment_distances_are_zero_where_segments_cross_and_the_nearest_end_otherwise():
    a, b = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    assert segment_distances(a, b, np.array([1.0, -1.0]), np.array([1.0, 1.0])) == 0.0
    assert segment_distances(a, b, np.array([1.0, 0.5]), np.array([1.0, 2.0])) == 0.5
    assert segment_distances(a, b, np.array([3.0, 0.0]), np.array([3.0, 0.0])) == 1.0  # a point
