"""The simulated BMI088 IMU of N Crazyflies: noisy, biased accelerometer and gyro readings."""

from __future__ import annotations

import math

from typing import NamedTuple

import numpy as np

from firmware_params.lps_params import ImuParams, load_estimator_params
from sim.jit import borrowed, kernel
from sim.kernel_records import borrowed_record
from sim.random_pool import NORMAL, RandomPool, next_normal

NORMALS_PER_DRONE = 12  # bias walk and white noise, accelerometer and gyro, three axes each


class ImuConstants(NamedTuple):
    """The BMI088's bias random walks and noise densities (SI units), and 1.0 when noise is on (else 0.0)."""

    acc_random_walk: float
    gyro_random_walk: float
    acc_noise_density: float
    gyro_noise_density: float
    noise_on: float


class ImuState(NamedTuple):
    """The IMUs of N drones: biases (N,3) that walk, the 1 kHz sums (N,3) of specific force and body rates the next
    reading averages, the last reading (N,3) (accelerometer m/s^2, gyro rad/s), and the constants."""

    acc_bias: np.ndarray
    gyro_bias: np.ndarray
    acc_sum: np.ndarray
    gyro_sum: np.ndarray
    acc: np.ndarray
    gyro: np.ndarray
    k: ImuConstants


class ImuInputError(ValueError):
    """An IMU request that cannot be served (a non-positive sample interval)."""


class Imu:
    """Accelerometer (m/s^2) and gyro (rad/s) readings of N drones in the body frame.

    A reading is truth + bias + white noise. The white noise has the BMI088's noise density;
    the bias starts at the residual the firmware's at-rest calibration leaves and drifts as a
    random walk, so a long flight sees slowly changing offsets the Kalman filter does not model.
    """

    def __init__(self, n: int, rng: np.random.Generator, noise_on: bool = True, params: ImuParams | None = None,
                 pool: RandomPool | None = None):
        self.n = int(n)
        self.pool = pool if pool is not None else RandomPool(rng)
        self.noise_on = bool(noise_on)
        self.params = params if params is not None else load_estimator_params().imu
        p = self.params
        acc_bias, gyro_bias = np.zeros((self.n, 3)), np.zeros((self.n, 3))
        if self.noise_on:
            acc_bias[:] = rng.normal(0.0, p.acc_bias_initial_std, (self.n, 3))
            gyro_bias[:] = rng.normal(0.0, p.gyro_bias_initial_std, (self.n, 3))
        constants = ImuConstants(
            float(p.acc_bias_random_walk), float(p.gyro_bias_random_walk), float(p.acc_noise_density),
            float(p.gyro_noise_density), float(self.noise_on),
        )
        self.record = ImuState(acc_bias, gyro_bias, *(np.zeros((self.n, 3)) for _ in range(4)), constants)

    @property
    def acc_bias(self) -> np.ndarray:
        """Current accelerometer biases (N, 3) in m/s^2."""
        return self.record.acc_bias.copy()

    @property
    def gyro_bias(self) -> np.ndarray:
        """Current gyro biases (N, 3) in rad/s."""
        return self.record.gyro_bias.copy()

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
        acc = np.ascontiguousarray(specific_force_body, dtype=float).reshape(self.n, 3)
        gyro = np.ascontiguousarray(omega_body, dtype=float).reshape(self.n, 3)
        readings = self.record._replace(acc=np.empty((self.n, 3)), gyro=np.empty((self.n, 3)))
        self.pool.reserve(0, NORMALS_PER_DRONE * self.n)
        imu_sample(acc, gyro, float(dt), readings, self.pool.record, 0, self.n)
        return readings.acc, readings.gyro


@kernel
def imu_sample(acc_mean, gyro_mean, dt, imu, pool, lo, hi):
    """The readings imu.acc, imu.gyro (N, 3) of the ideal means acc_mean, gyro_mean (N, 3) over dt; walks the biases.

    Per drone and axis, from the pool's normals: both biases walk, then each reading is the
    mean plus its bias plus white noise (see Imu.sample). Only drones lo..hi-1 are sampled, but
    the cursor passes every drone's NORMALS_PER_DRONE, so each drone gets the same numbers however
    the swarm is split.
    """
    acc_mean, gyro_mean, imu = borrowed(acc_mean), borrowed(gyro_mean), borrowed_record(imu)
    normal, cursor = borrowed(pool.normal), borrowed(pool.cursor)
    acc_bias, gyro_bias, acc, gyro, k = imu.acc_bias, imu.gyro_bias, imu.acc, imu.gyro, imu.k
    if k.noise_on == 0.0:
        for i in range(lo, hi):
            for axis in range(3):
                acc[i, axis] = acc_mean[i, axis]
                gyro[i, axis] = gyro_mean[i, axis]
        return
    root_dt = math.sqrt(dt)
    white_scale = 1.0 / math.sqrt(2.0 * dt)
    acc_walk, gyro_walk = k.acc_random_walk * root_dt, k.gyro_random_walk * root_dt
    acc_white, gyro_white = k.acc_noise_density * white_scale, k.gyro_noise_density * white_scale
    cursor[NORMAL] += NORMALS_PER_DRONE * lo
    for i in range(lo, hi):
        for axis in range(3):
            acc_bias[i, axis] += next_normal(normal, cursor) * acc_walk
            gyro_bias[i, axis] += next_normal(normal, cursor) * gyro_walk
            acc[i, axis] = acc_mean[i, axis] + (acc_bias[i, axis] + next_normal(normal, cursor) * acc_white)
            gyro[i, axis] = gyro_mean[i, axis] + (gyro_bias[i, axis] + next_normal(normal, cursor) * gyro_white)
    cursor[NORMAL] += NORMALS_PER_DRONE * (acc_mean.shape[0] - hi)
