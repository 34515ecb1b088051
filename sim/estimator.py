"""The onboard error-state extended Kalman filter of N simulated Crazyflies, batched over drones.

It follows the structure of the firmware's kalman_core: the state is the world position, the
body-frame velocity and a small attitude error about a reference quaternion; the IMU drives
the prediction (100 Hz, IMU averaged in between), process noise is added at the firmware's
1 kHz loop rate, TDoA and position measurements are sequential scalar updates, and after the
updates the attitude error is folded into the quaternion. Every array has the drones on its
first axis: covariances are (N, 9, 9), and the scalar updates of different drones run
together, one measurement per drone per round.
"""

from __future__ import annotations

import numpy as np

from firmware_params.lps_params import EstimatorParams, KalmanParams, load_estimator_params
from sim.lps import TdoaBatch

STATE_SIZE = 9
IDENTITY3 = np.eye(3)
POSITION = slice(0, 3)
VELOCITY = slice(3, 6)
ATTITUDE_ERROR = slice(6, 9)

# skew(v).reshape(9) == v @ SKEW_BASIS, skew(v) @ u == cross(v, u)
SKEW_BASIS = np.zeros((3, 9))
SKEW_BASIS[0, 5], SKEW_BASIS[0, 7] = -1.0, 1.0
SKEW_BASIS[1, 2], SKEW_BASIS[1, 6] = 1.0, -1.0
SKEW_BASIS[2, 1], SKEW_BASIS[2, 3] = -1.0, 1.0

# (q ⊗ (0, u)).reshape(4) == (u @ RIGHT_PRODUCT_BASIS).reshape(4, 4) @ q, quaternions (w, x, y, z)
RIGHT_PRODUCT_BASIS = np.zeros((3, 16))
for _row, _col, _axis, _sign in (
    (0, 1, 0, -1), (0, 2, 1, -1), (0, 3, 2, -1),
    (1, 0, 0, 1), (1, 2, 2, 1), (1, 3, 1, -1),
    (2, 0, 1, 1), (2, 1, 2, -1), (2, 3, 0, 1),
    (3, 0, 2, 1), (3, 1, 1, 1), (3, 2, 0, -1),
):
    RIGHT_PRODUCT_BASIS[_axis, 4 * _row + _col] = _sign

# rotation_matrix(q).reshape(9) == outer(q, q).reshape(16) @ QUATERNION_TO_ROTATION for a unit q (w, x, y, z)
QUATERNION_TO_ROTATION = np.zeros((16, 9))
for _entry, _terms in enumerate((
    ((0, 0, 1), (1, 1, 1), (2, 2, -1), (3, 3, -1)),
    ((1, 2, 2), (0, 3, -2)),
    ((1, 3, 2), (0, 2, 2)),
    ((1, 2, 2), (0, 3, 2)),
    ((0, 0, 1), (1, 1, -1), (2, 2, 1), (3, 3, -1)),
    ((2, 3, 2), (0, 1, -2)),
    ((1, 3, 2), (0, 2, -2)),
    ((2, 3, 2), (0, 1, 2)),
    ((0, 0, 1), (1, 1, -1), (2, 2, -1), (3, 3, 1)),
)):
    for _i, _j, _weight in _terms:
        QUATERNION_TO_ROTATION[4 * _i + _j, _entry] = _weight



class EstimatorInputError(ValueError):
    """Estimator input with the wrong shape or a meaningless value."""


def skew(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices (N, 3, 3) of vectors (N, 3)."""
    return (vectors @ SKEW_BASIS).reshape(-1, 3, 3)


def rotation_matrices(quaternions: np.ndarray) -> np.ndarray:
    """Body-to-world rotation matrices (N, 3, 3) of unit quaternions (N, 4) ordered (w, x, y, z)."""
    outer = quaternions[:, :, None] * quaternions[:, None, :]
    return (outer.reshape(-1, 16) @ QUATERNION_TO_ROTATION).reshape(-1, 3, 3)


def rotate_quaternions(quaternions: np.ndarray, rotation_vectors: np.ndarray) -> np.ndarray:
    """q ⊗ exp(theta / 2) for quaternions (N, 4) (w, x, y, z) and body-frame rotation vectors theta (N, 3), normalised."""
    angle = np.sqrt((rotation_vectors * rotation_vectors).sum(axis=1))
    half_sinc = np.sin(0.5 * angle) / np.maximum(angle, 1e-300)  # sin(angle / 2) / angle, 1/2 at 0
    product = ((rotation_vectors * half_sinc[:, None]) @ RIGHT_PRODUCT_BASIS).reshape(-1, 4, 4)
    rotated = np.cos(0.5 * angle)[:, None] * quaternions + (product @ quaternions[:, :, None])[:, :, 0]
    return rotated / np.sqrt((rotated * rotated).sum(axis=1))[:, None]


class KalmanEstimator:
    """The firmware's error-state EKF for N drones: position, body velocity and attitude error.

    Call predict at the prediction rate with the IMU averaged since the last call, then
    update_tdoa / update_position with what arrived; position, velocity, acceleration and
    quaternion are then the drone's stateEstimate, variance_position its kalman.varPX/Y/Z.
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
        self._noise_cache: tuple[float, np.ndarray] | None = None
        self._transition = np.zeros((self.n, STATE_SIZE, STATE_SIZE))
        self._outer = np.empty((self.n, STATE_SIZE, STATE_SIZE))  # scratch for K (P H^T)^T
        self._covariance_floor = np.where(np.eye(STATE_SIZE) > 0, p.min_covariance, -np.inf)  # (9, 9)
        self._transition[:, POSITION, POSITION] = np.eye(3)
        self.reset(np.ones(self.n, dtype=bool), initial_positions)

    # ----- externalised state -------------------------------------------------------------

    @property
    def position(self) -> np.ndarray:
        """Estimated positions (N, 3), world frame, m (stateEstimate.x/y/z)."""
        return self._x[:, POSITION].copy()

    @property
    def velocity(self) -> np.ndarray:
        """Estimated velocities (N, 3), world frame, m/s (stateEstimate.vx/vy/vz)."""
        return (self._rotation @ self._x[:, VELOCITY, None])[:, :, 0]

    @property
    def acceleration(self) -> np.ndarray:
        """Estimated accelerations (N, 3), world frame, gravity removed, m/s^2 (stateEstimate.ax/ay/az, in SI)."""
        world = (self._rotation @ self._acc[:, :, None])[:, :, 0]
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

        Velocity zero, level attitude with yaw 0, the firmware's initial covariance, and a
        fresh outlier filter; rows of `positions` outside the mask are ignored.
        """
        mask = self._mask_argument(mask)
        positions = self._positions_argument(positions)
        self._x[mask] = 0.0
        self._x[mask, POSITION] = positions[mask]
        self._initial_positions[mask] = positions[mask]
        self._q[mask] = (1.0, 0.0, 0.0, 0.0)
        self._rotation[mask] = np.eye(3)
        self._P[mask] = np.diag(self._initial_variance)
        self._acc[mask] = (0.0, 0.0, self.params.gravity_m_s2)
        self._outlier_level[mask] = 0.0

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
        acc = np.array(acc, dtype=float).reshape(self.n, 3)
        gyro = np.asarray(gyro, dtype=float).reshape(self.n, 3)
        self._acc[:] = acc
        if flying is not None:
            acc[np.asarray(flying, dtype=bool), :2] = 0.0
        g = self.params.gravity_m_s2
        rotation = self._rotation
        velocity = self._x[:, VELOCITY]
        theta = gyro * dt  # (N, 3) body rotation over dt
        turn = skew(theta)  # (N, 3, 3)

        transition = self._transition  # (N, 9, 9) the linearisation A; its constant blocks are set once
        np.multiply(rotation, dt, out=transition[:, POSITION, VELOCITY])
        np.multiply(rotation @ skew(velocity), -dt, out=transition[:, POSITION, ATTITUDE_ERROR])
        np.subtract(IDENTITY3, turn, out=transition[:, VELOCITY, VELOCITY])
        np.multiply(skew(rotation[:, 2, :]), -g * dt, out=transition[:, VELOCITY, ATTITUDE_ERROR])
        # exp(-[theta]x) to second order: I - [theta]x + [theta]x^2 / 2, with [theta]x^2 = theta theta^T - |theta|^2 I
        attitude = transition[:, ATTITUDE_ERROR, ATTITUDE_ERROR]
        np.multiply(theta[:, :, None], 0.5 * theta[:, None, :], out=attitude)
        attitude -= turn
        attitude += IDENTITY3 * (1.0 - 0.5 * (theta * theta).sum(axis=1))[:, None, None]
        self._P = transition @ self._P @ transition.transpose(0, 2, 1)

        body_step = velocity * dt + acc * (0.5 * dt * dt)
        self._x[:, POSITION] += np.einsum("nij,nj->ni", rotation, body_step)
        self._x[:, 2] -= 0.5 * g * dt * dt
        coriolis = np.einsum("nij,nj->ni", turn, velocity)  # (gyro x velocity) dt
        self._x[:, VELOCITY] += (acc * dt - g * dt * rotation[:, 2, :]) - coriolis
        self._q = rotate_quaternions(self._q, theta)
        self._rotation = rotation_matrices(self._q)

        self._P += self._process_noise(dt)
        self._bound_covariance()

    def update_tdoa(self, batch: TdoaBatch) -> None:
        """Fuse TDoA measurements (kalman_core's TDoA model) and fold the attitude error into the quaternion.

        Model h(p) = |p - pos_b| - |p - pos_a|, Jacobian (p - pos_b)/|p - pos_b| - (p - pos_a)/|p - pos_a|,
        relinearised before every scalar update. A drone's measurements are applied in
        time order, one per round; a round updates all drones that have a measurement in it.
        Outlier rejection: a difference longer than the anchors' separation is impossible and
        dropped; otherwise see _outlier_accept.
        """
        if batch.count == 0:
            return
        drone = np.asarray(batch.drone, dtype=int)
        if drone.min() < 0 or drone.max() >= self.n:
            raise EstimatorInputError(
                f"TDoA batch names drone {drone.max()} but this estimator has {self.n} drones; measure with the same swarm size"
            )
        rank = _round_of(drone)
        rounds = int(rank.max()) + 1
        anchors = np.zeros((rounds, self.n, 2, 3))  # (R, N, 2, 3): anchor A then B of each drone's measurement
        anchors[rank, drone, 0] = batch.pos_a
        anchors[rank, drone, 1] = batch.pos_b
        measured = np.zeros((rounds, self.n))
        measured[rank, drone] = batch.distance_diff
        variance = np.ones((rounds, self.n))
        variance[rank, drone] = batch.std**2
        separation = np.sqrt(((batch.pos_b - batch.pos_a) ** 2).sum(axis=1))
        possible = np.zeros((rounds, self.n), dtype=bool)
        possible[rank, drone] = np.abs(batch.distance_diff) <= separation
        for r in range(rounds):
            offsets = self._x[:, None, POSITION] - anchors[r]  # (N, 2, 3)
            distances = np.sqrt((offsets * offsets).sum(axis=2))  # (N, 2)
            units = offsets / np.maximum(distances, 1e-9)[:, :, None]
            jacobian = units[:, 1] - units[:, 0]  # (N, 3)
            error = measured[r] - (distances[:, 1] - distances[:, 0])
            usable = possible[r] & (distances.min(axis=1) > 0)
            self._scalar_update(jacobian, error, variance[r], usable, gate=True)
        self._bound_covariance()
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
        variance = np.broadcast_to(np.asarray(std, dtype=float) ** 2, (self.n,))
        for axis in range(3):
            jacobian = np.zeros((self.n, 3))
            jacobian[:, axis] = 1.0
            error = positions[:, axis] - self._x[:, axis]
            self._scalar_update(jacobian, error, variance, mask, gate=False)
        self._bound_covariance()
        self._finalize()

    # ----- internals ----------------------------------------------------------------------

    def _scalar_update(self, jacobian: np.ndarray, error: np.ndarray, variance: np.ndarray, usable: np.ndarray, gate: bool) -> None:
        """One scalar measurement per drone (N,) whose H is jacobian (N, 3) on position; drones not usable are untouched.

        Kalman gain K = P H^T / (H P H^T + R); state += K error; P -= K (H P). The firmware
        writes the covariance step in Joseph form; for the optimal gain it equals this
        symmetric form, which float64 keeps positive definite at these sizes.
        """
        ph = np.einsum("nij,nj->ni", self._P[:, :, POSITION], jacobian)  # (N, 9) P H^T
        innovation_variance = (jacobian * ph[:, POSITION]).sum(axis=1) + variance  # (N,)
        accept = usable & self._outlier_accept(error, innovation_variance, usable) if gate else usable
        gain = ph * (accept / innovation_variance)[:, None]  # (N, 9), zero where not accepted
        self._x += gain * error[:, None]
        np.multiply(gain[:, :, None], ph[:, None, :], out=self._outer)
        self._P -= self._outer

    def _outlier_accept(self, error: np.ndarray, innovation_variance: np.ndarray, usable: np.ndarray) -> np.ndarray:
        """Which TDoA samples (N,) to use, after the idea of the firmware's TDoA outlier filter.

        A sample within outlier_gate_sigmas innovation standard deviations is good. Every
        usable sample that is not good charges the drone's integrator by one, every good one
        drains it by outlier_accept_drain; while the integrator is at outlier_open_level or
        above the filter is open and takes every usable sample, so an estimate that drifted
        far away (long outage, wrong start) is pulled back instead of rejecting everything.
        """
        p = self.params
        good = error * error <= (p.outlier_gate_sigmas**2) * innovation_variance
        level = self._outlier_level
        is_open = level >= p.outlier_open_level
        charged = np.where(good, np.maximum(level - p.outlier_accept_drain, 0.0), np.minimum(level + 1.0, p.outlier_open_level))
        self._outlier_level = np.where(usable, charged, level)
        return good | is_open

    def _finalize(self) -> None:
        """Fold the attitude error into the reference quaternion and reset it to zero (kalmanCoreFinalize).

        The covariance follows the reset: attitude rows and columns go through
        G = I - skew(delta / 2), the error-state reset Jacobian. A drone whose position or
        velocity left the supervisor's bounds is re-initialised where it last started.
        """
        delta = self._x[:, ATTITUDE_ERROR]
        reset_jacobian = np.eye(3) - 0.5 * skew(delta)  # (N, 3, 3)
        self._P[:, ATTITUDE_ERROR, :] = reset_jacobian @ self._P[:, ATTITUDE_ERROR, :]
        self._P[:, :, ATTITUDE_ERROR] = self._P[:, :, ATTITUDE_ERROR] @ reset_jacobian.transpose(0, 2, 1)
        self._q = rotate_quaternions(self._q, delta)
        self._rotation = rotation_matrices(self._q)
        self._x[:, ATTITUDE_ERROR] = 0.0
        p = self.params
        lost = (np.abs(self._x[:, POSITION]) > p.max_position_m).any(axis=1) | (
            np.abs(self._x[:, VELOCITY]) > p.max_velocity_m_s
        ).any(axis=1)
        if lost.any():
            self.reset(lost, self._initial_positions)

    def _process_noise(self, dt: float) -> np.ndarray:
        """Covariance (9, 9), diagonal, added over dt: the firmware adds (noise * step)^2 terms on every 1 kHz loop."""
        if self._noise_cache is not None and self._noise_cache[0] == dt:
            return self._noise_cache[1]
        p = self.params
        step = p.process_noise_step_s
        loops = dt / step
        position_xy = (p.pNAcc_xy * step * step + p.pNVel * step + p.pNPos) ** 2
        position_z = (p.pNAcc_z * step * step + p.pNVel * step + p.pNPos) ** 2
        velocity_xy = (p.pNAcc_xy * step + p.pNVel) ** 2
        velocity_z = (p.pNAcc_z * step + p.pNVel) ** 2
        attitude_rp = (p.mNGyro_rollpitch * step + p.pNAtt) ** 2
        attitude_yaw = (p.mNGyro_yaw * step + p.pNAtt) ** 2
        noise = np.diag(loops * np.array(
            [position_xy, position_xy, position_z, velocity_xy, velocity_xy, velocity_z, attitude_rp, attitude_rp, attitude_yaw]
        ))
        self._noise_cache = (dt, noise)
        return noise

    def _bound_covariance(self) -> None:
        """Symmetrise P and keep it within the firmware's MIN/MAX_COVARIANCE (NaN becomes the maximum)."""
        covariance = self._P + self._P.transpose(0, 2, 1)
        covariance *= 0.5
        np.fmin(covariance, self.params.max_covariance, out=covariance)
        np.maximum(covariance, self._covariance_floor, out=covariance)
        self._P = covariance

    def _mask_argument(self, mask: np.ndarray) -> np.ndarray:
        """`mask` as a bool array (N,), or an EstimatorInputError naming the expected shape."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n,):
            raise EstimatorInputError(f"mask must have shape ({self.n},), got {mask.shape}")
        return mask

    def _positions_argument(self, positions: np.ndarray) -> np.ndarray:
        """`positions` as finite floats (N, 3), or an EstimatorInputError naming the expected shape."""
        positions = np.asarray(positions, dtype=float)
        if positions.shape != (self.n, 3) or not np.all(np.isfinite(positions)):
            raise EstimatorInputError(f"positions must be finite with shape ({self.n}, 3), got shape {positions.shape}")
        return positions


def _round_of(drone: np.ndarray) -> np.ndarray:
    """Round (M,) of each measurement of drones (M,): a drone's r-th measurement, in the given (time) order, is in round r."""
    m = drone.size
    by_drone = np.argsort(drone, kind="stable")
    sorted_drone = drone[by_drone]
    starts = np.ones(m, dtype=bool)
    starts[1:] = sorted_drone[1:] != sorted_drone[:-1]
    index = np.arange(m)
    rank = np.empty(m, dtype=int)
    rank[by_drone] = index - np.maximum.accumulate(np.where(starts, index, 0))
    return rank
