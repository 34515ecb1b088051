"""The simulated BMI088 IMU of N Crazyflies: noisy, biased accelerometer and gyro readings."""

from __future__ import annotations

import numpy as np

from firmware_params.lps_params import ImuParams, load_estimator_params


class ImuInputError(ValueError):
    """An IMU request that cannot be served (a non-positive sample interval)."""


class Imu:
    """Accelerometer (m/s^2) and gyro (rad/s) readings of N drones in the body frame.

    A reading is truth + bias + white noise. The white noise has the BMI088's noise density;
    the bias starts at the residual the firmware's at-rest calibration leaves and drifts as a
    random walk, so a long flight sees slowly changing offsets the Kalman filter does not model.
    """

    def __init__(self, n: int, rng: np.random.Generator, noise_on: bool = True, params: ImuParams | None = None):
        self.n = int(n)
        self.rng = rng
        self.noise_on = bool(noise_on)
        self.params = params if params is not None else load_estimator_params().imu
        if self.noise_on:
            self._acc_bias = rng.normal(0.0, self.params.acc_bias_initial_std, (self.n, 3))  # (N, 3) m/s^2
            self._gyro_bias = rng.normal(0.0, self.params.gyro_bias_initial_std, (self.n, 3))  # (N, 3) rad/s
        else:
            self._acc_bias = np.zeros((self.n, 3))
            self._gyro_bias = np.zeros((self.n, 3))

    @property
    def acc_bias(self) -> np.ndarray:
        """Current accelerometer biases (N, 3) in m/s^2."""
        return self._acc_bias.copy()

    @property
    def gyro_bias(self) -> np.ndarray:
        """Current gyro biases (N, 3) in rad/s."""
        return self._gyro_bias.copy()

    def sample(
        self, specific_force_body: np.ndarray, omega_body: np.ndarray, dt: float = 0.001
    ) -> tuple[np.ndarray, np.ndarray]:
        """Readings (acc (N, 3) m/s^2, gyro (N, 3) rad/s) averaged over the last `dt` seconds.

        specific_force_body (N, 3) is what an ideal accelerometer reads (acceleration minus
        gravity, in the body frame: +9.81 on z at rest), omega_body (N, 3) the body rates.
        The biases first walk for dt; white noise of one-sided density D averaged over dt has
        standard deviation D / sqrt(2 dt), so one call per 10 ms gives the same statistics
        as ten calls per millisecond averaged, and the caller picks whichever is cheaper.
        """
        if not dt > 0:
            raise ImuInputError(f"IMU sample interval must be positive, got {dt} s; pass the time the reading averages over")
        acc = np.array(specific_force_body, dtype=float)
        gyro = np.array(omega_body, dtype=float)
        if not self.noise_on:
            return acc, gyro
        p = self.params
        normals = self.rng.standard_normal((4, self.n, 3))
        root_dt = np.sqrt(dt)
        self._acc_bias += normals[0] * (p.acc_bias_random_walk * root_dt)
        self._gyro_bias += normals[1] * (p.gyro_bias_random_walk * root_dt)
        white_scale = 1.0 / np.sqrt(2.0 * dt)
        acc += self._acc_bias + normals[2] * (p.acc_noise_density * white_scale)
        gyro += self._gyro_bias + normals[3] * (p.gyro_noise_density * white_scale)
        return acc, gyro

