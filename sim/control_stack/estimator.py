"""The onboard error-state extended Kalman filter of N simulated Crazyflies.

It follows the structure of the firmware's kalman_core: the state is the world position, the
body-frame velocity and a small attitude error about a reference quaternion; the IMU drives
the prediction (100 Hz, IMU averaged in between), process noise is added at the firmware's
1 kHz loop rate, TDoA and position measurements are sequential scalar updates, each followed
by the covariance bounds, and after the updates the attitude error is folded into the
quaternion. The state of all drones lives in arrays with the drones on the first axis
(covariances (N, 9, 9)); the filter steps are compiled kernels (sim.jit) that walk the
drones, and a drone's measurements in time order, because the 9x9 algebra of one scalar
update costs far less than the numpy call overhead of doing it batched over drones.
"""

from __future__ import annotations

import math

from typing import NamedTuple

import numpy as np

from firmware_params.lps_params import EstimatorParams, KalmanParams, load_estimator_params
from sim.jit import borrowed, inlined_kernel, kernel
from sim.kernel_records import borrowed_record
from sim.lps import TdoaBatch

STATE_SIZE = 9  # x, y, z (world), px, py, pz (body velocity), d0, d1, d2 (attitude error)



class EstimatorConstants(NamedTuple):
    """The filter's constants from KalmanParams: gravity, covariance bounds, outlier gate, state bounds, noise step."""

    gravity: float
    max_covariance: float
    min_covariance: float
    gate_squared: float
    open_level: float
    accept_drain: float
    max_position: float
    max_velocity: float
    noise_step: float


class EstimatorState(NamedTuple):
    """The filters of N drones as the kernels take them: state (N, 9), reference quaternion (N, 4 wxyz), rotation
    (N, 3, 3), covariance (N, 9, 9), last averaged accelerometer (N, 3), outlier level (N,), where a reset restarts
    (N, 3), the initial variances (9,), the constants and the process noise (9,) per firmware loop."""

    x: np.ndarray
    q: np.ndarray
    rotation: np.ndarray
    covariance: np.ndarray
    acc: np.ndarray
    level: np.ndarray
    initial_positions: np.ndarray
    initial_variance: np.ndarray
    k: EstimatorConstants
    noise_per_loop: np.ndarray


class WorldEstimate(NamedTuple):
    """stateEstimate in the world frame as the controllers read it: position (N, 3), velocity (N, 3), attitude
    (N, 4 xyzw), and the attitude as the firmware's roll, pitch, yaw (N, 3) deg (pitch negated)."""

    pos: np.ndarray
    vel: np.ndarray
    quat: np.ndarray
    rpy_fw: np.ndarray


class EstimatorInputError(ValueError):
    """Estimator input with the wrong shape or a meaningless value."""


@inlined_kernel
def _bounded(value, diagonal, k):
    """A covariance entry within MAX_COVARIANCE (NaN becomes it) and, on the diagonal, at least MIN_COVARIANCE."""
    if math.isnan(value) or value > k.max_covariance:
        return k.max_covariance
    if diagonal and value < k.min_covariance:
        return k.min_covariance
    return value


@kernel
def _bound_covariance(p, k):
    """Symmetrise one covariance p (9, 9) and keep it within MIN/MAX_COVARIANCE (NaN becomes the maximum)."""
    for a in range(STATE_SIZE):
        for b in range(a, STATE_SIZE):
            value = _bounded(0.5 * (p[a, b] + p[b, a]), a == b, k)
            p[a, b] = value
            p[b, a] = value


@kernel
def _rotate_quaternion(q, i, tx, ty, tz):
    """q[i] := q[i] ⊗ exp(theta / 2), normalised, for the body-frame rotation vector theta; q rows are (w, x, y, z)."""
    angle = math.sqrt(tx * tx + ty * ty + tz * tz)
    half_sinc = 0.5 if angle == 0.0 else math.sin(0.5 * angle) / angle
    dw, dx, dy, dz = math.cos(0.5 * angle), tx * half_sinc, ty * half_sinc, tz * half_sinc
    w, x, y, z = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
    nw = w * dw - x * dx - y * dy - z * dz
    nx = w * dx + x * dw + y * dz - z * dy
    ny = w * dy - x * dz + y * dw + z * dx
    nz = w * dz + x * dy - y * dx + z * dw
    norm = math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
    q[i, 0], q[i, 1], q[i, 2], q[i, 3] = nw / norm, nx / norm, ny / norm, nz / norm


@kernel
def _rotation_matrix(q, rotation, i):
    """rotation[i] := the body-to-world matrix of the unit quaternion q[i] (w, x, y, z)."""
    w, x, y, z = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
    rotation[i, 0, 0] = w * w + x * x - y * y - z * z
    rotation[i, 0, 1] = 2.0 * (x * y - w * z)
    rotation[i, 0, 2] = 2.0 * (x * z + w * y)
    rotation[i, 1, 0] = 2.0 * (x * y + w * z)
    rotation[i, 1, 1] = w * w - x * x + y * y - z * z
    rotation[i, 1, 2] = 2.0 * (y * z - w * x)
    rotation[i, 2, 0] = 2.0 * (x * z - w * y)
    rotation[i, 2, 1] = 2.0 * (y * z + w * x)
    rotation[i, 2, 2] = w * w - x * x - y * y + z * z


@kernel
def predict_all(est, acc, gyro, flying, dt, lo, hi):
    """kalmanCorePredict and the process noise for drones lo..hi-1 (shapes as in KalmanEstimator).

    With theta = gyro dt the linearisation is
        A = [[I, R dt, -R [v]x dt], [0, I - [theta]x, -g [R^T e_z]x dt], [0, 0, exp(-[theta]x)]]
    (exp to second order); P := A P A^T exploits its zero blocks. The state moves with the
    rotated body velocity, the specific force (only its z axis when flying), gravity and the
    Coriolis term; the reference quaternion turns by theta. Then the process noise of dt worth
    of firmware loops (noise_per_loop (9,) variance each) is added to the diagonal and the
    covariance bounded.
    """
    est, acc, gyro, flying = borrowed_record(est), borrowed(acc), borrowed(gyro), borrowed(flying)
    state, q, rotation, covariance, noise_per_loop, k = est.x, est.q, est.rotation, est.covariance, est.noise_per_loop, est.k
    g = k.gravity
    loops = dt / k.noise_step
    transition = np.zeros((STATE_SIZE, STATE_SIZE))
    product = np.zeros((STATE_SIZE, STATE_SIZE))
    half_dt2 = 0.5 * dt * dt
    for i in range(lo, hi):
        r = rotation[i]
        p = covariance[i]
        vx, vy, vz = state[i, 3], state[i, 4], state[i, 5]
        tx, ty, tz = gyro[i, 0] * dt, gyro[i, 1] * dt, gyro[i, 2] * dt
        ax, ay, az = acc[i, 0], acc[i, 1], acc[i, 2]
        if flying[i]:
            ax, ay = 0.0, 0.0

        transition[:, :] = 0.0
        for a in range(3):
            transition[a, a] = 1.0
            for b in range(3):
                transition[a, 3 + b] = r[a, b] * dt
            transition[a, 6] = (vy * r[a, 2] - vz * r[a, 1]) * dt  # row a of -R [v]x is v x R_a
            transition[a, 7] = (vz * r[a, 0] - vx * r[a, 2]) * dt
            transition[a, 8] = (vx * r[a, 1] - vy * r[a, 0]) * dt
        transition[3, 3], transition[3, 4], transition[3, 5] = 1.0, tz, -ty
        transition[4, 3], transition[4, 4], transition[4, 5] = -tz, 1.0, tx
        transition[5, 3], transition[5, 4], transition[5, 5] = ty, -tx, 1.0
        c = -g * dt
        transition[3, 7], transition[3, 8] = -c * r[2, 2], c * r[2, 1]
        transition[4, 6], transition[4, 8] = c * r[2, 2], -c * r[2, 0]
        transition[5, 6], transition[5, 7] = -c * r[2, 1], c * r[2, 0]
        theta_sq = tx * tx + ty * ty + tz * tz
        transition[6, 6] = 1.0 + 0.5 * (tx * tx - theta_sq)
        transition[6, 7] = tz + 0.5 * tx * ty
        transition[6, 8] = -ty + 0.5 * tx * tz
        transition[7, 6] = -tz + 0.5 * ty * tx
        transition[7, 7] = 1.0 + 0.5 * (ty * ty - theta_sq)
        transition[7, 8] = tx + 0.5 * ty * tz
        transition[8, 6] = ty + 0.5 * tz * tx
        transition[8, 7] = -tx + 0.5 * tz * ty
        transition[8, 8] = 1.0 + 0.5 * (tz * tz - theta_sq)

        for b in range(STATE_SIZE):  # product = A P; A's row a is zero before column 3 (6 from row 6) but for I
            for a in range(3):
                total = p[a, b]
                for m in range(3, STATE_SIZE):
                    total += transition[a, m] * p[m, b]
                product[a, b] = total
            for a in range(3, 6):
                total = 0.0
                for m in range(3, STATE_SIZE):
                    total += transition[a, m] * p[m, b]
                product[a, b] = total
            for a in range(6, STATE_SIZE):
                total = 0.0
                for m in range(6, STATE_SIZE):
                    total += transition[a, m] * p[m, b]
                product[a, b] = total
        for a in range(STATE_SIZE):  # P = (A P) A^T, symmetric by construction; the same blocks of A
            for b in range(a, 3):
                total = product[a, b]
                for m in range(3, STATE_SIZE):
                    total += product[a, m] * transition[b, m]
                p[a, b] = total
                p[b, a] = total
            for b in range(max(a, 3), 6):
                total = 0.0
                for m in range(3, STATE_SIZE):
                    total += product[a, m] * transition[b, m]
                p[a, b] = total
                p[b, a] = total
            for b in range(max(a, 6), STATE_SIZE):
                total = 0.0
                for m in range(6, STATE_SIZE):
                    total += product[a, m] * transition[b, m]
                p[a, b] = total
                p[b, a] = total

        bx, by, bz = vx * dt + ax * half_dt2, vy * dt + ay * half_dt2, vz * dt + az * half_dt2
        state[i, 0] += r[0, 0] * bx + r[0, 1] * by + r[0, 2] * bz
        state[i, 1] += r[1, 0] * bx + r[1, 1] * by + r[1, 2] * bz
        state[i, 2] += r[2, 0] * bx + r[2, 1] * by + r[2, 2] * bz - g * half_dt2
        state[i, 3] = vx + ax * dt - (ty * vz - tz * vy) - g * dt * r[2, 0]
        state[i, 4] = vy + ay * dt - (tz * vx - tx * vz) - g * dt * r[2, 1]
        state[i, 5] = vz + az * dt - (tx * vy - ty * vx) - g * dt * r[2, 2]
        _rotate_quaternion(q, i, tx, ty, tz)
        _rotation_matrix(q, rotation, i)

        for a in range(STATE_SIZE):
            p[a, a] += loops * noise_per_loop[a]
        _bound_covariance(p, k)


@inlined_kernel
def _scalar_update(state, covariance, i, h0, h1, h2, error, variance, gated, level, k, ph):
    """One scalar measurement of drone i with H = (h0, h1, h2) on position (kalmanCoreScalarUpdate).

    K = P H^T / (H P H^T + R); state += K error; P -= K (H P), then the bounds. The firmware
    writes the covariance step in Joseph form; for the optimal gain it equals this symmetric
    form. With gated, the TDoA outlier filter (KalmanEstimator's docstring) decides first.
    Returns whether the sample was used; ph (9,) is scratch.
    """
    p = covariance[i]
    for a in range(STATE_SIZE):
        ph[a] = p[a, 0] * h0 + p[a, 1] * h1 + p[a, 2] * h2
    innovation_variance = h0 * ph[0] + h1 * ph[1] + h2 * ph[2] + variance
    if gated:
        good = error * error <= k.gate_squared * innovation_variance
        is_open = level[i] >= k.open_level
        if good:
            level[i] = max(level[i] - k.accept_drain, 0.0)
        else:
            level[i] = min(level[i] + 1.0, k.open_level)
        if not (good or is_open):
            return False
    scale = 1.0 / innovation_variance
    for a in range(STATE_SIZE):
        state[i, a] += ph[a] * scale * error
    for a in range(STATE_SIZE):  # P -= K ph^T, symmetrised and bounded in the same pass
        for b in range(a, STATE_SIZE):
            upper = p[a, b] - ph[a] * scale * ph[b]
            lower = p[b, a] - ph[b] * scale * ph[a]
            value = _bounded(0.5 * (upper + lower), a == b, k)
            p[a, b] = value
            p[b, a] = value
    return True


@inlined_kernel
def _tdoa_update(state, covariance, level, i, pos_a, a, pos_b, b, distance_diff, variance, k, ph):
    """One TDoA measurement of drone i between anchors pos_a[a] and pos_b[b] (rows of (., 3)): |p - B| - |p - A|.

    Jacobian (p - pos_b)/|p - pos_b| - (p - pos_a)/|p - pos_a| at the current estimate, so
    every update relinearises after the previous one. A difference longer than the anchors'
    separation is impossible and dropped before the outlier filter sees it.
    """
    ax, ay, az = state[i, 0] - pos_a[a, 0], state[i, 1] - pos_a[a, 1], state[i, 2] - pos_a[a, 2]
    bx, by, bz = state[i, 0] - pos_b[b, 0], state[i, 1] - pos_b[b, 1], state[i, 2] - pos_b[b, 2]
    to_a = math.sqrt(ax * ax + ay * ay + az * az)
    to_b = math.sqrt(bx * bx + by * by + bz * bz)
    sx, sy, sz = pos_b[b, 0] - pos_a[a, 0], pos_b[b, 1] - pos_a[a, 1], pos_b[b, 2] - pos_a[a, 2]
    separation = math.sqrt(sx * sx + sy * sy + sz * sz)
    if to_a == 0.0 or to_b == 0.0 or abs(distance_diff) > separation:
        return
    error = distance_diff - (to_b - to_a)
    _scalar_update(
        state, covariance, i, bx / to_b - ax / to_a, by / to_b - ay / to_a, bz / to_b - az / to_a,
        error, variance, True, level, k, ph,
    )


@kernel
def _update_tdoa(state, covariance, level, drone, pos_a, pos_b, distance_diff, std, k):
    """The TDoA measurements (M,) of a batch, in order, each on its drone (see _tdoa_update)."""
    state, covariance, level, drone = borrowed(state), borrowed(covariance), borrowed(level), borrowed(drone)
    pos_a, pos_b, distance_diff, std = borrowed(pos_a), borrowed(pos_b), borrowed(distance_diff), borrowed(std)
    ph = np.empty(STATE_SIZE)
    for m in range(drone.shape[0]):
        _tdoa_update(state, covariance, level, drone[m], pos_a, m, pos_b, m, distance_diff[m], std[m] * std[m], k, ph)


@inlined_kernel
def fuse_tdoa(est, tags, values, count, anchor_positions, std, ph):
    """The first `count` TDoA measurements of the LPS kernel's buffers (sim.lps.measure_tags), all with one std."""
    state, covariance, level, k = est.x, est.covariance, est.level, est.k
    for m in range(count):
        _tdoa_update(state, covariance, level, tags[0, m], anchor_positions, tags[1, m], anchor_positions, tags[2, m],
                     values[0, m], std * std, k, ph)


@kernel
def _update_position(state, covariance, mask, positions, variance, level, k):
    """External positions (N, 3) of the drones in mask (N,): three scalar updates each (kalmanCoreUpdateWithPosition)."""
    ph = np.empty(STATE_SIZE)
    h = np.zeros(3)
    for i in range(state.shape[0]):
        if mask[i]:
            for axis in range(3):
                h[:] = 0.0
                h[axis] = 1.0
                _scalar_update(
                    state, covariance, i, h[0], h[1], h[2], positions[i, axis] - state[i, axis], variance[i], False, level, k, ph
                )


@kernel
def reset_rows(mask, positions, est):
    """Re-initialise the drones in mask (N,) at positions (N, 3) (KalmanEstimator.reset)."""
    state, q, rotation, covariance, acc, level = est.x, est.q, est.rotation, est.covariance, est.acc, est.level
    initial_positions, initial_variance, k = est.initial_positions, est.initial_variance, est.k
    for i in range(state.shape[0]):
        if mask[i]:
            for a in range(STATE_SIZE):
                state[i, a] = 0.0
                for b in range(STATE_SIZE):
                    covariance[i, a, b] = 0.0
                covariance[i, a, a] = min(initial_variance[a], k.max_covariance)
            for axis in range(3):
                state[i, axis] = positions[i, axis]
                initial_positions[i, axis] = positions[i, axis]
                for b in range(3):
                    rotation[i, axis, b] = 1.0 if axis == b else 0.0
                acc[i, axis] = 0.0
            acc[i, 2] = k.gravity
            q[i, 0], q[i, 1], q[i, 2], q[i, 3] = 1.0, 0.0, 0.0, 0.0
            level[i] = 0.0


@kernel
def world_estimate(est, estimate, lo, hi):
    """stateEstimate of drones lo..hi-1: position, world velocity R v and attitude (xyzw) into estimate's arrays."""
    state, q, rotation = est.x, est.q, est.rotation
    position, velocity, quaternion_xyzw = estimate.pos, estimate.vel, estimate.quat
    for i in range(lo, hi):
        for axis in range(3):
            position[i, axis] = state[i, axis]
            velocity[i, axis] = (
                rotation[i, axis, 0] * state[i, 3] + rotation[i, axis, 1] * state[i, 4] + rotation[i, axis, 2] * state[i, 5]
            )
        quaternion_xyzw[i, 0], quaternion_xyzw[i, 1], quaternion_xyzw[i, 2] = q[i, 1], q[i, 2], q[i, 3]
        quaternion_xyzw[i, 3] = q[i, 0]


@kernel
def finalize_all(est, lo, hi):
    """kalmanCoreFinalize for drones lo..hi-1 with a nonzero attitude error; returns the drones out of bounds (N,).

    The error delta is folded into the quaternion (q := q ⊗ exp(delta / 2)) and reset to zero;
    the covariance follows through the reset Jacobian G = I - [delta / 2]x on the attitude
    rows and columns. A drone whose position or velocity left the supervisor's bounds is
    flagged for re-initialisation.
    """
    est = borrowed_record(est)
    state, q, rotation, covariance, k = est.x, est.q, est.rotation, est.covariance, est.k
    lost = np.zeros(state.shape[0], dtype=np.bool_)
    reset_jacobian = np.zeros((3, 3))
    rows = np.zeros((3, STATE_SIZE))
    for i in range(lo, hi):
        d0, d1, d2 = 0.5 * state[i, 6], 0.5 * state[i, 7], 0.5 * state[i, 8]
        if d0 != 0.0 or d1 != 0.0 or d2 != 0.0:
            p = covariance[i]
            reset_jacobian[0, 0], reset_jacobian[0, 1], reset_jacobian[0, 2] = 1.0, d2, -d1
            reset_jacobian[1, 0], reset_jacobian[1, 1], reset_jacobian[1, 2] = -d2, 1.0, d0
            reset_jacobian[2, 0], reset_jacobian[2, 1], reset_jacobian[2, 2] = d1, -d0, 1.0
            for a in range(3):
                for b in range(STATE_SIZE):
                    rows[a, b] = (
                        reset_jacobian[a, 0] * p[6, b] + reset_jacobian[a, 1] * p[7, b] + reset_jacobian[a, 2] * p[8, b]
                    )
            for a in range(3):
                for b in range(STATE_SIZE):
                    p[6 + a, b] = rows[a, b]
            for a in range(STATE_SIZE):
                c0, c1, c2 = p[a, 6], p[a, 7], p[a, 8]
                for b in range(3):
                    p[a, 6 + b] = c0 * reset_jacobian[b, 0] + c1 * reset_jacobian[b, 1] + c2 * reset_jacobian[b, 2]
            _bound_covariance(p, k)
            _rotate_quaternion(q, i, state[i, 6], state[i, 7], state[i, 8])
            _rotation_matrix(q, rotation, i)
            state[i, 6], state[i, 7], state[i, 8] = 0.0, 0.0, 0.0
        for axis in range(3):
            if abs(state[i, axis]) > k.max_position or abs(state[i, 3 + axis]) > k.max_velocity:
                lost[i] = True
    return lost


class KalmanEstimator:
    """The firmware's error-state EKF for N drones: position, body velocity and attitude error.

    Call predict at the prediction rate with the IMU averaged since the last call, then
    update_tdoa / update_position with what arrived; position, velocity, acceleration and
    quaternion are then the drone's stateEstimate, variance_position its kalman.varPX/Y/Z.

    TDoA outlier filter, after the idea of the firmware's: a sample within outlier_gate_sigmas
    innovation standard deviations is good. Every sample that is not good charges the drone's
    integrator by one, every good one drains it by outlier_accept_drain; while the integrator
    is at outlier_open_level the filter is open and takes every sample, so an estimate that
    drifted far away (long outage, wrong start) is pulled back instead of rejecting everything.
    """

    def __init__(self, n: int, initial_positions: np.ndarray, params: EstimatorParams | KalmanParams | None = None):
        if params is None:
            params = load_estimator_params()
        self.params: KalmanParams = params.kalman if isinstance(params, EstimatorParams) else params
        self.n = int(n)
        initial_positions = self._positions_argument(initial_positions)
        p = self.params
        self._x = np.zeros((self.n, STATE_SIZE))  # (N, 9): position, body velocity, attitude error
        self._q = np.zeros((self.n, 4))  # (N, 4) reference attitude, (w, x, y, z)
        self._rotation = np.zeros((self.n, 3, 3))  # (N, 3, 3) body to world
        self._P = np.zeros((self.n, STATE_SIZE, STATE_SIZE))  # (N, 9, 9)
        self._acc = np.zeros((self.n, 3))  # (N, 3) last averaged accelerometer reading, body frame
        self._outlier_level = np.zeros(self.n)  # (N,) integrator of recent TDoA rejections
        self._initial_positions = np.zeros((self.n, 3))  # (N, 3) where a supervisor reset restarts
        self._initial_variance = np.array(
            [p.std_initial_position_xy**2] * 2 + [p.std_initial_position_z**2] + [p.std_initial_velocity**2] * 3
            + [p.std_initial_attitude_rollpitch**2] * 2 + [p.std_initial_attitude_yaw**2]
        )
        self._k = EstimatorConstants(
            float(p.gravity_m_s2), float(p.max_covariance), float(p.min_covariance), float(p.outlier_gate_sigmas**2),
            float(p.outlier_open_level), float(p.outlier_accept_drain), float(p.max_position_m), float(p.max_velocity_m_s),
            float(p.process_noise_step_s),
        )
        self._noise_per_loop = self._process_noise_per_loop()
        self.record = EstimatorState(self._x, self._q, self._rotation, self._P, self._acc, self._outlier_level,
                                     self._initial_positions, self._initial_variance, self._k, self._noise_per_loop)
        self._not_flying = np.zeros(self.n, dtype=bool)
        self.reset(np.ones(self.n, dtype=bool), initial_positions)

    # ----- externalised state -------------------------------------------------------------

    @property
    def position(self) -> np.ndarray:
        """Estimated positions (N, 3), world frame, m (stateEstimate.x/y/z)."""
        return self._x[:, 0:3].copy()

    @property
    def velocity(self) -> np.ndarray:
        """Estimated velocities (N, 3), world frame, m/s (stateEstimate.vx/vy/vz)."""
        return np.einsum("nij,nj->ni", self._rotation, self._x[:, 3:6])

    @property
    def acceleration(self) -> np.ndarray:
        """Estimated accelerations (N, 3), world frame, gravity removed, m/s^2 (stateEstimate.ax/ay/az, in SI)."""
        world = np.einsum("nij,nj->ni", self._rotation, self._acc)
        world[:, 2] -= self.params.gravity_m_s2
        return world

    @property
    def quaternion(self) -> np.ndarray:
        """Estimated attitudes (N, 4), body to world, ordered (x, y, z, w) like stateEstimate.qx/qy/qz/qw."""
        return self._q[:, [1, 2, 3, 0]]

    @property
    def variance_position(self) -> np.ndarray:
        """Position variances (N, 3), m^2 (kalman.varPX/varPY/varPZ)."""
        return self._P[:, [0, 1, 2], [0, 1, 2]]

    @property
    def covariance(self) -> np.ndarray:
        """Full error-state covariances (N, 9, 9): position, body velocity, attitude error."""
        return self._P.copy()

    # ----- filter steps -------------------------------------------------------------------

    def reset(self, mask: np.ndarray, positions: np.ndarray) -> None:
        """Re-initialise drones `mask` (N,) at `positions` (N, 3) (kalman.resetEstimation with kalman.initialX/Y/Z).

        Velocity zero, level attitude with yaw 0, the firmware's initial covariance as its first
        bounds check leaves it (the 100 m initial xy deviation capped at MAX_COVARIANCE), and a
        fresh outlier filter; rows of `positions` outside the mask are ignored.
        """
        mask = self._mask_argument(mask)
        positions = self._positions_argument(positions)
        reset_rows(mask, positions, self.record)

    def predict(self, dt: float, acc: np.ndarray, gyro: np.ndarray, flying: np.ndarray | None = None) -> None:
        """Propagate every drone `dt` seconds with its averaged IMU (acc (N, 3) m/s^2, gyro (N, 3) rad/s, body frame).

        The firmware's kalmanCorePredict: position moves with the rotated body velocity,
        velocity with the specific force, gravity and the Coriolis term, the reference
        attitude with the gyro; the covariance goes through the linearisation A P A^T.
        Drones with flying (N,) True use only the z axis of the accelerometer, as the firmware
        does in flight (the x/y specific force of a flying quadrotor is mostly drag).
        Then the process noise of dt worth of 1 kHz firmware loops is added.
        """
        if not dt > 0:
            raise EstimatorInputError(f"prediction interval must be positive, got {dt} s; pass the time since the last predict")
        acc = np.ascontiguousarray(acc, dtype=float).reshape(self.n, 3)
        gyro = np.ascontiguousarray(gyro, dtype=float).reshape(self.n, 3)
        flying = self._not_flying if flying is None else np.ascontiguousarray(flying, dtype=bool)
        self._acc[:] = acc
        predict_all(self.record, acc, gyro, flying, float(dt), 0, self.n)

    def update_tdoa(self, batch: TdoaBatch) -> None:
        """Fuse TDoA measurements (kalman_core's TDoA model) in batch order, then fold the attitude errors in.

        Each drone's measurements are applied in the batch's (time) order, each relinearised
        at the estimate the previous one left; see the class docstring for the outlier filter.
        """
        if batch.count == 0:
            return
        drone = np.ascontiguousarray(batch.drone, dtype=np.int64)
        if drone.min() < 0 or drone.max() >= self.n:
            raise EstimatorInputError(
                f"TDoA batch names drone {drone.max()} but this estimator has {self.n} drones; measure with the same swarm size"
            )
        _update_tdoa(
            self._x, self._P, self._outlier_level, drone,
            np.ascontiguousarray(batch.pos_a, dtype=float), np.ascontiguousarray(batch.pos_b, dtype=float),
            np.ascontiguousarray(batch.distance_diff, dtype=float), np.ascontiguousarray(batch.std, dtype=float), self._k,
        )
        self._finalize()

    def update_position(self, mask: np.ndarray, positions: np.ndarray, std: float | np.ndarray | None = None) -> None:
        """Fuse external positions (N, 3) of drones `mask` (N,), one scalar update per axis (kalmanCoreUpdateWithPosition).

        std (scalar or (N,), m) defaults to the firmware's locSrv.extPosStdDev.
        """
        mask = self._mask_argument(mask)
        positions = self._positions_argument(positions)
        if not mask.any():
            return
        std = self.params.ext_pos_std_m if std is None else std
        variance = np.ascontiguousarray(np.broadcast_to(np.asarray(std, dtype=float) ** 2, (self.n,)))
        _update_position(self._x, self._P, mask, np.ascontiguousarray(positions), variance, self._outlier_level, self._k)
        self._finalize()

    # ----- internals ----------------------------------------------------------------------

    def _finalize(self) -> None:
        """Fold the attitude errors into the quaternions; re-initialise drones that left the supervisor's bounds."""
        lost = finalize_all(self.record, 0, self.n)
        if lost.any():
            self.reset(lost, self._initial_positions)

    def _process_noise_per_loop(self) -> np.ndarray:
        """Variance (9,) the firmware adds on each 1 kHz loop: (noise * step)^2 terms."""
        p = self.params
        step = p.process_noise_step_s
        position_xy = (p.pNAcc_xy * step * step + p.pNVel * step + p.pNPos) ** 2
        position_z = (p.pNAcc_z * step * step + p.pNVel * step + p.pNPos) ** 2
        velocity_xy = (p.pNAcc_xy * step + p.pNVel) ** 2
        velocity_z = (p.pNAcc_z * step + p.pNVel) ** 2
        attitude_rp = (p.mNGyro_rollpitch * step + p.pNAtt) ** 2
        attitude_yaw = (p.mNGyro_yaw * step + p.pNAtt) ** 2
        return np.array(
            [position_xy, position_xy, position_z, velocity_xy, velocity_xy, velocity_z, attitude_rp, attitude_rp, attitude_yaw]
        )

    def _mask_argument(self, mask: np.ndarray) -> np.ndarray:
        """`mask` as a bool array (N,), or an EstimatorInputError naming the expected shape."""
        mask = np.ascontiguousarray(mask, dtype=bool)
        if mask.shape != (self.n,):
            raise EstimatorInputError(f"mask must have shape ({self.n},), got {mask.shape}")
        return mask

    def _positions_argument(self, positions: np.ndarray) -> np.ndarray:
        """`positions` as finite floats (N, 3), or an EstimatorInputError naming the expected shape."""
        positions = np.asarray(positions, dtype=float)
        if positions.shape != (self.n, 3) or not np.all(np.isfinite(positions)):
            raise EstimatorInputError(f"positions must be finite with shape ({self.n}, 3), got shape {positions.shape}")
        return positions
