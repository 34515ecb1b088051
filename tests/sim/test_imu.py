"""The simulated BMI088: white noise from the noise densities, residual biases that drift."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from firmware_params.lps_params import load_estimator_params
from sim.imu import Imu, ImuInputError

PARAMS = load_estimator_params().imu
HOVER = np.array([0.0, 0.0, 9.81])


def without_bias():
    return dataclasses.replace(
        PARAMS, gyro_bias_initial_std=0.0, gyro_bias_random_walk=0.0, acc_bias_initial_std=0.0, acc_bias_random_walk=0.0
    )


def test_noise_free_imu_reads_the_true_specific_force_and_rates():
    imu = Imu(2, np.random.default_rng(0), noise_on=False)
    force = np.array([HOVER, [0.1, -0.2, 9.0]])
    rates = np.array([[0.0, 0.0, 0.0], [0.3, -0.1, 1.0]])
    acc, gyro = imu.sample(force, rates)
    np.testing.assert_array_equal(acc, force)
    np.testing.assert_array_equal(gyro, rates)


@pytest.mark.parametrize("dt", [0.001, 0.01])
def test_white_noise_of_a_reading_averaged_over_dt_is_density_over_root_two_dt(dt):
    imu = Imu(20000, np.random.default_rng(1), params=without_bias())
    acc, gyro = imu.sample(np.tile(HOVER, (20000, 1)), np.zeros((20000, 3)), dt)
    assert (acc - HOVER).std() == pytest.approx(PARAMS.acc_noise_density / np.sqrt(2 * dt), rel=0.02)
    assert gyro.std() == pytest.approx(PARAMS.gyro_noise_density / np.sqrt(2 * dt), rel=0.02)


def test_ten_1_ms_readings_averaged_have_the_noise_of_one_10_ms_reading():
    n = 20000
    imu = Imu(n, np.random.default_rng(2), params=without_bias())
    readings = [imu.sample(np.tile(HOVER, (n, 1)), np.zeros((n, 3)), 0.001)[1] for _ in range(10)]
    assert np.mean(readings, axis=0).std() == pytest.approx(PARAMS.gyro_noise_density / np.sqrt(2 * 0.01), rel=0.02)


def test_biases_start_at_the_residual_the_firmware_calibration_leaves():
    imu = Imu(20000, np.random.default_rng(3))
    assert imu.gyro_bias.std() == pytest.approx(PARAMS.gyro_bias_initial_std, rel=0.02)
    assert imu.acc_bias.std() == pytest.approx(PARAMS.acc_bias_initial_std, rel=0.02)


def test_biases_drift_as_a_random_walk():
    n = 5000
    imu = Imu(n, np.random.default_rng(4))
    start_gyro, start_acc = imu.gyro_bias, imu.acc_bias
    for _ in range(100):
        imu.sample(np.tile(HOVER, (n, 1)), np.zeros((n, 3)), 0.1)
    assert (imu.gyro_bias - start_gyro).std() == pytest.approx(PARAMS.gyro_bias_random_walk * np.sqrt(10.0), rel=0.05)
    assert (imu.acc_bias - start_acc).std() == pytest.approx(PARAMS.acc_bias_random_walk * np.sqrt(10.0), rel=0.05)


def test_readings_are_offset_by_the_bias():
    n = 4
    imu = Imu(n, np.random.default_rng(5), params=dataclasses.replace(PARAMS, gyro_bias_random_walk=0.0, acc_bias_random_walk=0.0))
    samples = [imu.sample(np.tile(HOVER, (n, 1)), np.zeros((n, 3)), 0.01) for _ in range(2000)]
    np.testing.assert_allclose(np.mean([gyro for _, gyro in samples], axis=0), imu.gyro_bias, atol=2e-4)
    np.testing.assert_allclose(np.mean([acc for acc, _ in samples], axis=0) - HOVER, imu.acc_bias, atol=1.5e-3)


def test_same_seed_gives_identical_readings():
    first, second = Imu(3, np.random.default_rng(6)), Imu(3, np.random.default_rng(6))
    for _ in range(5):
        a, b = first.sample(np.tile(HOVER, (3, 1)), np.ones((3, 3))), second.sample(np.tile(HOVER, (3, 1)), np.ones((3, 3)))
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])



def test_a_non_positive_sample_interval_is_refused():
    with pytest.raises(ImuInputError, match="must be positive"):
        Imu(1, np.random.default_rng(7)).sample(HOVER[None], np.zeros((1, 3)), 0.0)
