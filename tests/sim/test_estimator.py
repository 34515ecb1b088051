"""The onboard error-state EKF: IMU prediction, TDoA and position updates, outlier rejection, reset, accuracy."""

from __future__ import annotations

import numpy as np
import pytest

from firmware_params import ConfigError, load_anchors
from firmware_params.lps_params import DEFAULT_ESTIMATOR_PARAMS, load_estimator_params
from sim.control_stack.estimator import EstimatorInputError, KalmanEstimator
from sim.imu import Imu
from sim.lps import TdoaBatch, Tdoa3Lps

DT = 0.01
G = load_estimator_params().kalman.gravity_m_s2
KALMAN = load_estimator_params().kalman
HOVER_PLACES = np.array([[2.0, 1.5, 1.0], [2.0, 0.25, 1.0], [0.3, 0.3, 1.0], [2.0, 1.5, 0.3], [2.0, 1.5, 2.0]])


def fly(truth, seed: int, start, duration: float, noise_on: bool = True, estimator=None, lps=None, outage=None):
    """Run IMU + LPS + EKF along truth(t) -> (positions (N, 3), world accelerations (N, 3)), level, yaw 0.

    Returns the estimator and the estimate errors (T, N, 3) at every prediction.
    """
    rng = np.random.default_rng(seed)
    positions, _ = truth(0.0)
    n = positions.shape[0]
    lps = lps if lps is not None else Tdoa3Lps(load_anchors(), rng, noise_on=noise_on)
    imu = Imu(n, rng, noise_on=noise_on)
    estimator = estimator if estimator is not None else KalmanEstimator(n, start)
    outage = np.zeros(n, dtype=bool) if outage is None else outage
    errors = []
    for step in range(int(round(duration / DT))):
        t = step * DT
        positions, accelerations = truth(t)
        acc, gyro = imu.sample(accelerations + [0.0, 0.0, G], np.zeros((n, 3)), DT)
        estimator.predict(DT, acc, gyro)
        estimator.update_tdoa(lps.measure(t, DT, positions, outage))
        errors.append(estimator.position - truth(t + DT)[0])
    return estimator, np.array(errors)


def banked_circle(t):
    """A flying drone circling (2, 1.5, 1) at 0.6 m and 1.5 rad/s, thrust along body z, yaw held at 0.

    Returns position (1, 3), body-to-world rotation (3, 3), specific force in the body (1, 3)
    and body rates (1, 3): the tilt follows the centripetal acceleration round the circle.
    """
    rate, radius = 1.5, 0.6
    offset = radius * np.array([np.cos(rate * t), np.sin(rate * t), 0.0])
    thrust = -rate**2 * offset + [0.0, 0.0, G]
    body_z = thrust / np.linalg.norm(thrust)
    body_y = np.cross(body_z, [1.0, 0.0, 0.0])
    body_y /= np.linalg.norm(body_y)
    rotation = np.column_stack([np.cross(body_y, body_z), body_y, body_z])
    rates = rate * (rotation.T @ [0.0, 0.0, 1.0] - [0.0, 0.0, 1.0])
    return (np.array([2.0, 1.5, 1.0]) + offset)[None], rotation, np.array([[0.0, 0.0, np.linalg.norm(thrust)]]), rates[None]


def hovering(places):
    return lambda t: (places, np.zeros_like(places))


def circling(t):
    """A drone circling (2, 1.5, 1) at radius 0.8 m and 0.5 rad/s (0.4 m/s)."""
    rate, radius = 0.5, 0.8
    angle = rate * t
    position = np.array([[2.0 + radius * np.cos(angle), 1.5 + radius * np.sin(angle), 1.0]])
    acceleration = -rate**2 * (position - [2.0, 1.5, 1.0])
    return position, acceleration


def rms(errors, axes):
    return float(np.sqrt((errors[..., axes] ** 2).sum(axis=-1).mean()))


def test_static_drone_converges_from_a_wrong_initial_position():
    place = HOVER_PLACES[:1]
    _, errors = fly(hovering(place), seed=1, start=place + [[1.0, -0.8, 0.5]], duration=6.0)
    assert np.linalg.norm(errors[-100:], axis=-1).max() < 0.25


def test_hover_error_rms_is_in_the_5_to_15_cm_range_lps_users_report():
    _, errors = fly(hovering(HOVER_PLACES), seed=2, start=HOVER_PLACES, duration=25.0)
    settled = errors[500:]
    total = rms(settled, [0, 1, 2])
    print(f"hover RMS xy {rms(settled, [0, 1]):.3f} m, z {rms(settled, [2]):.3f} m, 3-D {total:.3f} m")
    assert 0.05 <= total <= 0.15
    assert rms(settled, [0, 1]) <= 0.15 and rms(settled, [2]) <= 0.15


def test_hover_error_is_below_a_centimetre_without_lps_and_imu_noise():
    _, errors = fly(hovering(HOVER_PLACES), seed=3, start=HOVER_PLACES + 0.3, duration=10.0, noise_on=False)
    assert rms(errors[-200:], [0, 1, 2]) < 0.01


def test_moving_drone_converges_from_a_wrong_start_and_is_tracked_within_lps_accuracy():
    start = circling(0.0)[0] + [[0.5, 0.5, -0.3]]
    _, errors = fly(circling, seed=4, start=start, duration=20.0)
    assert rms(errors[500:], [0, 1, 2]) < 0.15


def test_flying_drone_in_a_banked_turn_has_its_tilt_and_position_estimated():
    rng = np.random.default_rng(15)
    lps, imu = Tdoa3Lps(load_anchors(), rng), Imu(1, rng)
    estimator = KalmanEstimator(1, banked_circle(0.0)[0] + [[0.3, -0.3, 0.2]])
    position_errors, tilt_errors = [], []
    for step in range(1500):
        t = step * DT
        position, rotation, force, rates = banked_circle(t)
        acc, gyro = imu.sample(force, rates, DT)
        estimator.predict(DT, acc, gyro, flying=np.array([True]))
        estimator.update_tdoa(lps.measure(t, DT, position, np.array([False])))
        x, y, z, w = estimator.quaternion[0]
        estimated_body_z = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)]
        true_position, true_rotation = banked_circle(t + DT)[:2]
        position_errors.append(estimator.position[0] - true_position[0])
        tilt_errors.append(np.arccos(np.clip(np.dot(estimated_body_z, true_rotation[:, 2]), -1.0, 1.0)))
    assert np.degrees(np.arccos(banked_circle(0.0)[1][2, 2])) > 7.0  # a real bank, not a level flight
    tilt_rms_deg = np.degrees(np.sqrt(np.mean(np.square(tilt_errors[500:]))))
    print(f"banked turn: position RMS {rms(np.array(position_errors[500:]), [0, 1, 2]):.3f} m, tilt RMS {tilt_rms_deg:.2f} deg")
    assert rms(np.array(position_errors[500:]), [0, 1, 2]) < 0.15
    assert tilt_rms_deg < 2.0


def test_velocity_estimate_of_a_moving_drone_follows_the_truth():
    estimator, _ = fly(circling, seed=5, start=circling(0.0)[0], duration=15.0)
    t = 15.0
    true_velocity = 0.5 * 0.8 * np.array([-np.sin(0.5 * t), np.cos(0.5 * t), 0.0])
    assert np.linalg.norm(estimator.velocity[0] - true_velocity) < 0.15


def test_noise_free_imu_at_rest_keeps_the_estimate_still():
    estimator = KalmanEstimator(2, np.array([[1.0, 1.0, 1.0], [3.0, 2.0, 0.5]]))
    for _ in range(1000):
        estimator.predict(DT, np.tile([0.0, 0.0, G], (2, 1)), np.zeros((2, 3)))
    np.testing.assert_allclose(estimator.position, [[1.0, 1.0, 1.0], [3.0, 2.0, 0.5]], atol=1e-9)
    np.testing.assert_allclose(estimator.velocity, 0.0, atol=1e-9)


def test_attitude_follows_the_gyro():
    estimator = KalmanEstimator(1, np.zeros((1, 3)))
    for _ in range(200):
        estimator.predict(DT, [[0.0, 0.0, G]], [[0.0, 0.0, 0.5]])
    np.testing.assert_allclose(estimator.quaternion, [[0.0, 0.0, np.sin(0.5), np.cos(0.5)]], atol=1e-9)


def test_velocity_is_reported_in_the_world_frame():
    estimator = KalmanEstimator(1, np.zeros((1, 3)))
    for _ in range(100):
        estimator.predict(DT, [[0.0, 0.0, G]], [[0.0, 0.0, np.pi / 2]])  # a quarter turn about z
    for _ in range(10):
        estimator.predict(DT, [[1.0, 0.0, G]], [[0.0, 0.0, 0.0]])  # push along body x, now world y
    np.testing.assert_allclose(estimator.velocity, [[0.0, 0.1, 0.0]], atol=1e-6)


def test_acceleration_is_world_frame_without_gravity():
    estimator = KalmanEstimator(1, np.zeros((1, 3)))
    estimator.predict(DT, [[0.5, 0.0, G + 1.0]], [[0.0, 0.0, 0.0]])
    np.testing.assert_allclose(estimator.acceleration, [[0.5, 0.0, 1.0]], atol=1e-12)


def test_flying_drones_ignore_the_horizontal_accelerometer():
    estimator = KalmanEstimator(2, np.zeros((2, 3)))
    for _ in range(10):
        estimator.predict(DT, [[1.0, 0.0, G], [1.0, 0.0, G]], np.zeros((2, 3)), flying=np.array([True, False]))
    assert estimator.velocity[0, 0] == 0.0
    assert estimator.velocity[1, 0] == pytest.approx(0.1)


def test_reset_reinitialises_only_the_masked_drones():
    estimator, _ = fly(hovering(HOVER_PLACES[:2]), seed=6, start=HOVER_PLACES[:2], duration=3.0)
    kept_position, kept_variance = estimator.position[1], estimator.variance_position[1]
    estimator.reset(np.array([True, False]), np.array([[0.5, 0.5, 0.0], [9.0, 9.0, 9.0]]))
    np.testing.assert_array_equal(estimator.position, [[0.5, 0.5, 0.0], kept_position])
    np.testing.assert_array_equal(estimator.velocity[0], 0.0)
    np.testing.assert_array_equal(estimator.quaternion[0], [0.0, 0.0, 0.0, 1.0])
    initial = np.minimum([KALMAN.std_initial_position_xy**2] * 2 + [KALMAN.std_initial_position_z**2], KALMAN.max_covariance)
    np.testing.assert_allclose(estimator.variance_position[0], initial)
    np.testing.assert_array_equal(estimator.variance_position[1], kept_variance)


def test_reset_drone_converges_again_on_lps():
    place = HOVER_PLACES[:1]
    estimator, _ = fly(hovering(place), seed=7, start=place, duration=2.0)
    estimator.reset(np.array([True]), np.array([[0.0, 0.0, 0.0]]))
    _, errors = fly(hovering(place), seed=8, start=None, duration=6.0, estimator=estimator)
    assert np.linalg.norm(errors[-100:], axis=-1).max() < 0.25


def test_initial_variance_is_capped_at_the_firmware_maximum_covariance():
    estimator = KalmanEstimator(1, np.zeros((1, 3)))
    assert KALMAN.std_initial_position_xy**2 > KALMAN.max_covariance
    assert estimator.variance_position[0, 0] == KALMAN.max_covariance


def test_variance_shrinks_with_tdoa_updates_and_grows_during_an_outage():
    place = HOVER_PLACES[:1]
    estimator, _ = fly(hovering(place), seed=9, start=place, duration=3.0)
    converged = estimator.variance_position[0].copy()
    assert np.all(converged < 0.01)
    fly(hovering(place), seed=10, start=None, duration=2.0, estimator=estimator, outage=np.array([True]))
    assert np.all(estimator.variance_position[0] > 2 * converged)


def single(pos_a, pos_b, distance_diff, drone=0):
    return TdoaBatch(
        drone=np.array([drone]), anchor_a=np.array([0]), anchor_b=np.array([1]),
        pos_a=np.array([pos_a], dtype=float), pos_b=np.array([pos_b], dtype=float),
        distance_diff=np.array([distance_diff]), std=np.array([0.15]), time=np.array([0.0]),
    )


def converged_at(place):
    estimator, _ = fly(hovering(place[None]), seed=11, start=place[None], duration=3.0, noise_on=False)
    return estimator


def test_a_tdoa_sample_with_a_large_error_is_rejected():
    place = np.array([2.0, 1.5, 1.0])
    estimator = converged_at(place)
    anchor_a, anchor_b = np.array([0.0, 0.0, 0.15]), np.array([4.0, 3.0, 2.45])
    truth = np.linalg.norm(place - anchor_b) - np.linalg.norm(place - anchor_a)
    before = estimator.position
    estimator.update_tdoa(single(anchor_a, anchor_b, truth + 1.5))
    np.testing.assert_array_equal(estimator.position, before)
    estimator.update_tdoa(single(anchor_a, anchor_b, truth + 0.1))
    assert np.linalg.norm(estimator.position - before) > 1e-4


def test_a_distance_difference_longer_than_the_anchor_separation_is_impossible_and_dropped():
    estimator = KalmanEstimator(1, np.array([[2.0, 1.5, 1.0]]))
    before = estimator.position
    estimator.update_tdoa(single([0.0, 0.0, 0.15], [0.0, 0.0, 2.45], 2.5))
    np.testing.assert_array_equal(estimator.position, before)


def test_a_tenth_of_the_packets_being_outliers_barely_changes_the_hover_error():
    hover_rms = {}
    for rate in (0.0, 0.1):
        lps = Tdoa3Lps(load_anchors(), np.random.default_rng(16), outlier_rate=rate)  # same multipath either way
        _, errors = fly(hovering(HOVER_PLACES), seed=16, start=HOVER_PLACES, duration=15.0, lps=lps)
        hover_rms[rate] = rms(errors[500:], [0, 1, 2])
    assert hover_rms[0.1] < 1.25 * hover_rms[0.0]


def test_outlier_filter_opens_so_a_confident_but_wrong_estimate_recovers():
    place = np.array([[2.0, 1.5, 1.0]])
    estimator = KalmanEstimator(1, place + [[1.2, -0.9, 0.0]])
    for _ in range(20):
        estimator.update_position(np.array([True]), place + [[1.2, -0.9, 0.0]], std=0.01)  # confidently wrong
    _, errors = fly(hovering(place), seed=12, start=None, duration=6.0, estimator=estimator)
    assert np.linalg.norm(errors[0]) > 1.0
    assert np.linalg.norm(errors[-100:], axis=-1).max() < 0.25


def test_update_position_pulls_the_masked_drones_to_the_external_position():
    estimator = KalmanEstimator(2, np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 1.0]]))
    estimator.update_position(np.array([True, False]), np.array([[1.5, 0.5, 0.8], [0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(estimator.position[0], [1.5, 0.5, 0.8], atol=1e-3)
    np.testing.assert_array_equal(estimator.position[1], [2.0, 2.0, 1.0])


def test_measurements_of_several_drones_in_one_batch_update_each_drone_only_with_its_own():
    places = HOVER_PLACES[:3]
    lps = Tdoa3Lps(load_anchors(), np.random.default_rng(13), noise_on=False)
    estimator = KalmanEstimator(3, places + [[0.5, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, -0.5, 0.0]])
    batch = lps.measure(0.0, 0.3, places, np.array([False, True, False]))
    estimator.update_tdoa(batch)
    np.testing.assert_array_equal(estimator.position[1], places[1])
    assert np.linalg.norm(estimator.position[0] - places[0]) < 0.5
    assert np.linalg.norm(estimator.position[2] - places[2]) < 0.5


def test_same_inputs_and_seed_give_identical_estimates():
    first, errors_first = fly(circling, seed=14, start=circling(0.0)[0] + 0.2, duration=2.0)
    second, errors_second = fly(circling, seed=14, start=circling(0.0)[0] + 0.2, duration=2.0)
    np.testing.assert_array_equal(errors_first, errors_second)
    np.testing.assert_array_equal(first.covariance, second.covariance)


def test_wrong_shapes_are_refused_with_the_expected_shape():
    estimator = KalmanEstimator(2, np.zeros((2, 3)))
    with pytest.raises(EstimatorInputError, match=r"\(2, 3\)"):
        estimator.reset(np.array([True, True]), np.zeros((3, 3)))
    with pytest.raises(EstimatorInputError, match="drone 5"):
        estimator.update_tdoa(single([0, 0, 0], [1, 1, 1], 0.1, drone=5))


def test_estimator_file_with_a_negative_noise_is_refused_naming_the_key(tmp_path):
    path = tmp_path / "estimator.yaml"
    path.write_text(DEFAULT_ESTIMATOR_PARAMS.read_text().replace("pNAcc_z: 1.0", "pNAcc_z: -1.0"))
    with pytest.raises(ConfigError, match="kalman.pNAcc_z: must be positive"):
        load_estimator_params(path)


def test_estimator_file_converts_the_imu_datasheet_units_to_si(tmp_path):
    text = DEFAULT_ESTIMATOR_PARAMS.read_text()
    for key in ("gyro_noise_density_dps_per_rthz", "acc_noise_density_ug_per_rthz", "acc_bias_initial_std_mg"):
        start = text.index(key + ":")
        text = text[:start] + f"{key}: 1.0" + text[text.index("\n", start):]
    path = tmp_path / "estimator.yaml"
    path.write_text(text)
    imu = load_estimator_params(path).imu
    assert imu.gyro_noise_density == pytest.approx(np.pi / 180)  # 1 deg/s/sqrt(Hz)
    assert imu.acc_noise_density == pytest.approx(9.80665e-6)  # 1 ug/sqrt(Hz)
    assert imu.acc_bias_initial_std == pytest.approx(9.80665e-3)  # 1 mg
