"""The TDoA3 LPS model: transmit schedule, pairing, packet loss, noise, outliers, outages, anchor knowledge."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from firmware_params import AnchorLayout, ConfigError, load_anchors
from firmware_params.lps_params import DEFAULT_LPS_PARAMS, load_lps_params
from sim.lps import LpsConfigError, Tdoa3Lps

CENTRE = np.array([2.0, 1.5, 1.0])


def run(lps: Tdoa3Lps, positions: np.ndarray, duration: float, outage=None, dt: float = 0.01):
    """All batches over [0, duration) in windows of dt, as lists of arrays concatenated."""
    n = positions.shape[0]
    outage = np.zeros(n, dtype=bool) if outage is None else outage
    batches = [lps.measure(step * dt, dt, positions, outage) for step in range(int(round(duration / dt)))]
    return {field.name: np.concatenate([getattr(b, field.name) for b in batches]) for field in dataclasses.fields(batches[0])}


def true_difference(positions: np.ndarray, layout: AnchorLayout, drone, anchor_a, anchor_b) -> np.ndarray:
    index = {int(anchor_id): i for i, anchor_id in enumerate(layout.ids)}
    pa = layout.positions[[index[int(a)] for a in anchor_a]]
    pb = layout.positions[[index[int(b)] for b in anchor_b]]
    p = positions[drone]
    return np.linalg.norm(p - pb, axis=1) - np.linalg.norm(p - pa, axis=1)


def layout_of(count: int) -> AnchorLayout:
    rng = np.random.default_rng(count)
    return AnchorLayout(np.arange(count), rng.uniform([0, 0, 0], [4, 3, 2.5], (count, 3)))


def test_each_of_eight_anchors_transmits_at_50_hz_so_the_system_sends_400_packets_per_second():
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(1), noise_on=False)
    out = run(lps, CENTRE[None], 20.0)
    per_anchor = np.bincount(out["anchor_b"], minlength=8) / 20.0
    assert lps.anchor_rate_hz == 50.0
    np.testing.assert_allclose(per_anchor, 50.0, atol=1.5)
    assert out["drone"].size / 20.0 == pytest.approx(400.0, abs=3.0)


@pytest.mark.parametrize("count, rate", [(4, 50.0), (10, 40.0), (30, 20.0)])
def test_anchor_rate_is_total_over_anchors_clamped_to_20_50_hz(count, rate):
    assert Tdoa3Lps(layout_of(count), np.random.default_rng(0)).anchor_rate_hz == pytest.approx(rate)


def test_transmit_intervals_are_randomised_by_at_most_10_ms():
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(2), noise_on=False)
    out = run(lps, CENTRE[None], 10.0)
    intervals = np.concatenate([np.diff(out["time"][out["anchor_b"] == anchor]) for anchor in range(8)])
    assert intervals.min() >= 0.010 - 1e-12 and intervals.max() <= 0.030 + 1e-12
    assert intervals.std() > 0.004


def test_measurements_arrive_in_time_order_within_the_window():
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(3))
    batch = lps.measure(0.5, 0.05, np.tile(CENTRE, (4, 1)), np.zeros(4, dtype=bool))
    assert np.all(np.diff(batch.time) >= 0)
    assert np.all((batch.time >= 0.0) & (batch.time < 0.55))


def test_a_tag_pairs_two_different_anchors():
    out = run(Tdoa3Lps(load_anchors(), np.random.default_rng(4)), np.tile(CENTRE, (5, 1)), 2.0)
    assert np.all(out["anchor_a"] != out["anchor_b"])
    assert set(np.unique(out["anchor_a"])) == set(range(8))


def test_first_packet_after_an_outage_has_no_partner_to_pair_with():
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(5), noise_on=False)
    positions = np.tile(CENTRE, (2, 1))
    run(lps, positions, 1.0, outage=np.array([False, True]))
    batch = lps.measure(1.0, 0.01, positions, np.zeros(2, dtype=bool))
    times_listening = batch.time[batch.drone == 0]
    times_returning = batch.time[batch.drone == 1]
    assert times_listening.size >= 1
    np.testing.assert_array_equal(times_returning, times_listening[1:])


def test_drones_in_an_outage_receive_no_packets():
    out = run(Tdoa3Lps(load_anchors(), np.random.default_rng(6)), np.tile(CENTRE, (3, 1)), 2.0, outage=np.array([False, True, False]))
    counts = np.bincount(out["drone"], minlength=3)
    assert counts[1] == 0 and counts[0] > 700 and counts[2] > 700


def test_packets_are_lost_at_the_configured_rate():
    n = 200
    loss = load_lps_params().packet_loss
    out = run(Tdoa3Lps(load_anchors(), np.random.default_rng(7)), np.tile(CENTRE, (n, 1)), 2.0)
    transmissions = np.unique(out["time"]).size  # with 200 tags every packet reaches someone
    # a measurement needs this packet (1 - loss) and a partner's latest one (almost surely one of 7)
    assert out["drone"].size / (n * transmissions) == pytest.approx(1.0 - loss, abs=0.003)


def test_noise_free_measurements_are_exact_distance_differences():
    layout = load_anchors()
    positions = np.array([CENTRE, [0.4, 2.6, 0.3]])
    out = run(Tdoa3Lps(layout, np.random.default_rng(8), noise_on=False), positions, 1.0)
    expected = true_difference(positions, layout, out["drone"], out["anchor_a"], out["anchor_b"])
    np.testing.assert_allclose(out["distance_diff"], expected, atol=1e-12)


def test_error_standard_deviation_is_the_configured_0_15_m_over_many_positions():
    rng = np.random.default_rng(9)
    layout = load_anchors()
    positions = rng.uniform(-20.0, 20.0, (4000, 3))
    out = run(Tdoa3Lps(layout, rng), positions, 0.05)
    error = out["distance_diff"] - true_difference(positions, layout, out["drone"], out["anchor_a"], out["anchor_b"])
    assert abs(error.mean()) < 0.005
    assert error.std() == pytest.approx(0.15, rel=0.05)


def test_a_hovering_tag_sees_a_constant_multipath_error_plus_white_noise():
    params = load_lps_params()
    layout = load_anchors()
    out = run(Tdoa3Lps(layout, np.random.default_rng(10)), CENTRE[None], 30.0)
    error = out["distance_diff"] - true_difference(CENTRE[None], layout, out["drone"], out["anchor_a"], out["anchor_b"])
    pair = out["anchor_a"] * 8 + out["anchor_b"]
    pair_means = np.array([error[pair == p].mean() for p in np.unique(pair)])
    within_pair = np.concatenate([error[pair == p] - error[pair == p].mean() for p in np.unique(pair)])
    assert within_pair.std() == pytest.approx(params.std_m * np.sqrt(params.white_variance_share), rel=0.05)
    assert pair_means.std() > 0.03


def test_outliers_appear_at_the_requested_rate():
    rng = np.random.default_rng(11)
    layout = load_anchors()
    positions = np.tile(CENTRE, (100, 1))
    out = run(Tdoa3Lps(layout, rng, outlier_rate=0.1), positions, 1.0)
    error = out["distance_diff"] - true_difference(positions, layout, out["drone"], out["anchor_a"], out["anchor_b"])
    assert np.mean(np.abs(error) > 0.5) == pytest.approx(0.1, abs=0.01)
    assert np.abs(error).max() <= load_lps_params().outlier_max_m + 1.0


def test_batch_reports_the_anchor_positions_the_tag_believes_while_truth_drives_the_measurement():
    layout = load_anchors()
    lps = Tdoa3Lps(layout, np.random.default_rng(12), noise_on=False)
    believed = layout.positions[0] + np.array([0.3, -0.2, 0.1])
    lps.set_known_positions([0], [believed])
    out = run(lps, CENTRE[None], 1.0)
    np.testing.assert_array_equal(out["pos_a"][out["anchor_a"] == 0], np.tile(believed, ((out["anchor_a"] == 0).sum(), 1)))
    np.testing.assert_array_equal(out["pos_b"][out["anchor_b"] == 3], np.tile(layout.positions[3], ((out["anchor_b"] == 3).sum(), 1)))
    expected = true_difference(CENTRE[None], layout, out["drone"], out["anchor_a"], out["anchor_b"])
    np.testing.assert_allclose(out["distance_diff"], expected, atol=1e-12)


def test_measurements_carry_the_firmware_tdoa3_stddev():
    out = run(Tdoa3Lps(load_anchors(), np.random.default_rng(13), std_m=0.3), CENTRE[None], 0.5)
    np.testing.assert_array_equal(out["std"], 0.15)


def test_configuring_an_anchor_the_layout_lacks_is_refused_with_its_id():
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(14))
    with pytest.raises(LpsConfigError, match="anchor 9 is not in the layout"):
        lps.set_known_positions([9], [[1.0, 1.0, 1.0]])


def test_measure_refuses_a_different_number_of_tags():
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(15))
    lps.measure(0.0, 0.01, np.tile(CENTRE, (3, 1)), np.zeros(3, dtype=bool))
    with pytest.raises(LpsConfigError, match="serves 3 tags"):
        lps.measure(0.01, 0.01, np.tile(CENTRE, (4, 1)), np.zeros(4, dtype=bool))


def test_same_seed_gives_identical_measurements():
    positions = np.random.default_rng(0).uniform(0, 3, (6, 3))
    first = run(Tdoa3Lps(load_anchors(), np.random.default_rng(42), outlier_rate=0.05), positions, 1.0)
    second = run(Tdoa3Lps(load_anchors(), np.random.default_rng(42), outlier_rate=0.05), positions, 1.0)
    for name, values in first.items():
        np.testing.assert_array_equal(values, second[name])


def test_lps_model_file_with_an_unknown_key_is_refused_naming_the_key(tmp_path):
    path = tmp_path / "lps.yaml"
    path.write_text(DEFAULT_LPS_PARAMS.read_text() + "packet_los: 0.1\n")
    with pytest.raises(ConfigError, match="packet_los: unknown key"):
        load_lps_params(path)


def test_lps_model_file_refuses_a_packet_loss_that_drops_everything(tmp_path):
    path = tmp_path / "lps.yaml"
    path.write_text(DEFAULT_LPS_PARAMS.read_text().replace("packet_loss: 0.05", "packet_loss: 1.0"))
    with pytest.raises(ConfigError, match="packet_loss: must be below 1"):
        load_lps_params(path)
