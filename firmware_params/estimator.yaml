# The onboard state estimator of the simulated Crazyflie: the firmware's error-state extended
# Kalman filter and the BMI088 IMU that feeds it. Read by firmware_params/lps_params.py
# (load_estimator_params); sim/control_stack/estimator.py and sim/imu.py use it.
type: estimator_model
version: '1'

kalman:
  # Loop timing ([FW] src/modules/src/estimator/estimator_kalman.c, crazyflie-facts E.3): the
  # estimator task wakes every stabilizer tick (1 kHz) and adds process noise on every wake-up;
  # it predicts at PREDICT_RATE = 100 Hz with the IMU averaged since the previous prediction.
  predict_rate_hz: 100.0
  process_noise_step_s: 0.001
  # Process and gyro noise, firmware defaults ([FW] src/modules/interface/kalman_core/
  # kalman_core_params_defaults.h; crazyflie-facts C: kalman.pNAcc_xy, pNAcc_z, pNVel, pNPos,
  # pNAtt, mNGyro_rollpitch, mNGyro_yaw).
  pNAcc_xy: 0.5
  pNAcc_z: 1.0
  pNVel: 0.0
  pNPos: 0.0
  pNAtt: 0.0
  mNGyro_rollpitch: 0.1
  mNGyro_yaw: 0.1
  # Initial standard deviations after (re)initialisation (same header: stdDevInitialPosition_xy,
  # stdDevInitialPosition_z, stdDevInitialVelocity, stdDevInitialAttitude_rollpitch/_yaw).
  # The initial position itself is kalman.initialX/Y/Z (0 by default), given per drone to reset().
  std_initial_position_xy: 100.0
  std_initial_position_z: 1.0
  std_initial_velocity: 0.01
  std_initial_attitude_rollpitch: 0.01
  std_initial_attitude_yaw: 0.01
  # Covariance bounds applied after every step ([FW] src/modules/src/kalman_core/kalman_core.c,
  # MAX_COVARIANCE and MIN_COVARIANCE).
  max_covariance: 100.0
  min_covariance: 1.0e-6
  # The supervisor re-initialises the filter when the state leaves these bounds
  # ([FW] src/modules/src/kalman_supervisor.c, maxPosition and maxVelocity).
  max_position_m: 100.0
  max_velocity_m_s: 10.0
  # Gravity as the firmware uses it ([FW] src/modules/interface/physicalConstants.h, GRAVITY_MAGNITUDE).
  gravity_m_s2: 9.81
  # Standard deviation of an external position (CRTP localization type 0) unless the caller
  # gives one ([FW] src/modules/src/crtp_localization_service.c, locSrv.extPosStdDev).
  ext_pos_std_m: 0.01
  # TDoA outlier rejection, after the idea of the firmware's outlier filter ([FW]
  # src/modules/src/kalman_core/outlierFilterTdoa.c): a sample whose distance difference is
  # larger than the anchors' separation is impossible and always dropped; otherwise a sample is
  # good when its innovation is within gate_sigmas innovation standard deviations. Good samples
  # are used and drain an integrator by accept_drain; every other sample charges it by one, and
  # once it reaches open_level the filter is open (uses every sample) until good samples drain
  # it again, so a filter that has lost its position recovers. The numbers are this project's choice.
  outlier_gate_sigmas: 3.0
  outlier_open_level: 40.0
  outlier_accept_drain: 0.5

imu:
  # Bosch BMI088 (crazyflie-facts E.5), datasheet BST-BMI088-DS001 section 1 (specification):
  # gyro output noise density 0.014 deg/s/sqrt(Hz), accelerometer 175 ug/sqrt(Hz).
  gyro_noise_density_dps_per_rthz: 0.014
  acc_noise_density_ug_per_rthz: 175.0
  # Biases. The firmware measures the gyro bias at rest before flight and scales the
  # accelerometer so it reads 1 g at rest ([FW] src/hal/src/sensors_bmi088_bmp3xx.c,
  # processGyroBias and processAccScale), so what remains in flight is a small residual that
  # drifts slowly (datasheet bias stability 2 deg/h). Residual sizes and random-walk
  # densities are modelling choices of this project.
  gyro_bias_initial_std_dps: 0.05
  gyro_bias_random_walk_dps_per_rts: 0.001
  acc_bias_initial_std_mg: 2.0
  acc_bias_random_walk_mg_per_rts: 0.05
