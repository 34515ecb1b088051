"""A 3-D flock lands in waves, the lowest first, each drone on a spot no earlier one landed on; a planar one at once."""

import numpy as np

from cfswarm.landing_order import landing_spots, landing_waves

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
