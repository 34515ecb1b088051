# The param and log tables of contents that firmware 2026.08 builds for a Crazyflie 2.1 (CONFIG_PLATFORM_CF2,
# default Kconfig) with a Loco deck fitted, as facts read from the PARAM_GROUP/LOG_GROUP definitions of
# bitcraze/crazyflie-firmware tag 2026.08 ([FW], paths under src/). A group is listed once per source file
# that defines it, as the firmware's linker places one section per file. Only files the default build
# compiles are listed (src/**/Kbuild with the Kconfig defaults): the deck drivers that default to y, the
# Kalman estimator (no UKF), the quadrotor power distribution; entries behind #ifdefs a default build leaves
# unset (TDoA3 hybrid mode, DSHOT RPM, Madgwick, raw gyro and secondary IMU logs, CLOCK_CORRECTION logging,
# maxsonar, proximity, extrx logs) are left out. DECK_ZRANGER defaults to n, but DECK_FLOW (default y) selects
# it, so zranger.c and its deck.bcZRanger are built. Not built, so absent: deck.bcBigQuad, deck.bcCPPM,
# deck.bcGTGPS, deck.bcServo, sys.armed (no longer in 2026.08).
#
# type: the C type of PARAM_ADD/LOG_ADD (uint8 .. float, fp16); flags: core (PARAM_CORE/LOG_CORE, bit 0x20 of
# a param's TOC type), readonly (PARAM_RONLY, 0x40), persistent (PARAM_PERSISTENT, reported as extended 0x10).
# Param value: what the param reads after boot on the simulated drone. Params the simulator models take their
# value and behaviour from firmware_params.yaml (which must agree on type and flags) and carry no value here;
# the value of the others is the C initialiser in the named file, or the platform default it names
# (platform_defaults_cf2.h, kalman_core_params_defaults.h, tdoaEngine.h), or the boot state of the simulated
# drone (deck.bc*: only the Loco deck, bcLoco and its old name bcDWM1000, is fitted); a param given no value
# reads 0 (its variable is set at run time by code the simulator does not run). cpu.id0..2 are a made-up
# STM32 unique id; the emulator adds the drone's index to id0 so every drone differs.
# Log feed: the simulated quantity the variable reports, `array[column]` of the swarm's log arrays, times
# scale (e.g. m -> mm); est_acceleration_g is in g as the firmware logs it, est_velocity_body the velocity in
# the body frame (the Kalman PX/PY/PZ states), anchor_distance[k] the distance from the drone to LPS anchor k,
# anchor_state the bit mask of anchors present, supervisor_flag[b] bit b of supervisor.info,
# mem_tester_write_errors the memory tester's write error count (mem.c), constant a fixed value.
# kalman.varPX/PY/PZ are fed the position variance as before (the firmware's are the body-velocity
# variances; cfswarm/cflib_backend/link.py reads them as position variance). A variable with no feed logs 0.
type: firmware_toc
version: '1'
firmware: '2026.08'
params:
  - group: activeMarker
    source: "[FW] src/deck/drivers/src/activeMarkerDeck.c"
    entries:
      - {name: front, type: uint8, flags: [core, persistent]}
      - {name: back, type: uint8, flags: [core, persistent]}
      - {name: left, type: uint8, flags: [core, persistent]}
      - {name: right, type: uint8, flags: [core, persistent]}
      - {name: mode, type: uint8, flags: [core, persistent], value: 3}
      - {name: poll, type: uint8, value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/activeMarkerDeck.c"
    entries:
      - {name: bcActiveMarker, type: uint8, flags: [core, readonly], value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/aideck.c"
    entries:
      - {name: bcAI, type: uint8, flags: [core, readonly], value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/bccam_deck.c"
    entries:
      - {name: bcCam, type: uint8, flags: [core, readonly], value: 0}
      - {name: bcCamLink, type: uint8, flags: [readonly]}
  - group: deck
    source: "[FW] src/deck/drivers/src/buzzdeck.c"
    entries:
      - {name: bcBuzzer, type: uint8, flags: [core, readonly], value: 0}
  - group: colorLedBot
    source: "[FW] src/deck/drivers/src/color_led_deck.c"
    entries:
      - {name: wrgb8888, type: uint32}
      - {name: brightCorr, type: uint8}
  - group: colorLedTop
    source: "[FW] src/deck/drivers/src/color_led_deck.c"
    entries:
      - {name: wrgb8888, type: uint32}
      - {name: brightCorr, type: uint8}
  - group: deck
    source: "[FW] src/deck/drivers/src/color_led_deck.c"
    entries:
      - {name: bcColorLedBot, type: uint8, flags: [core, readonly]}
      - {name: bcColorLedTop, type: uint8, flags: [core, readonly]}
  - group: deckTest
    source: "[FW] src/deck/drivers/src/color_led_deck.c"
    entries:
      - {name: bcColorLedBot, type: uint8, flags: [core, readonly]}
      - {name: bcColorLedTop, type: uint8, flags: [core, readonly]}
  - group: motion
    source: "[FW] src/deck/drivers/src/flowdeck_v1v2.c"
    entries:
      - {name: disable, type: uint8, value: 0}
      - {name: adaptive, type: uint8, value: 0}
      - {name: flowStdFixed, type: float, flags: [core, persistent], value: 2.0}
  - group: deck
    source: "[FW] src/deck/drivers/src/flowdeck_v1v2.c"
    entries:
      - {name: bcFlow, type: uint8, flags: [core, readonly], value: 0}
      - {name: bcFlow2, type: uint8, flags: [core, readonly], value: 0}
  - group: ring
    source: "[FW] src/deck/drivers/src/ledring12.c"
    entries:
      - {name: effect, type: uint8, flags: [core, persistent]}
      - {name: neffect, type: uint32, flags: [core, readonly]}
      - {name: solidRed, type: uint8, flags: [core]}
      - {name: solidGreen, type: uint8, flags: [core]}
      - {name: solidBlue, type: uint8, flags: [core]}
      - {name: headlightEnable, type: uint8, flags: [core], value: 0}
      - {name: emptyCharge, type: float, flags: [core]}
      - {name: fullCharge, type: float, flags: [core]}
      - {name: fadeColor, type: uint32, flags: [core], value: 0}
      - {name: fadeTime, type: float, flags: [core], value: 0.5}
  - group: system
    source: "[FW] src/deck/drivers/src/ledring12.c"
    entries:
      - {name: highlight, type: uint8, flags: [core]}
  - group: deck
    source: "[FW] src/deck/drivers/src/ledring12.c"
    entries:
      - {name: bcLedRing, type: uint8, flags: [core, readonly], value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/lighthouse.c"
    entries:
      - {name: bcLighthouse4, type: uint8, flags: [core, readonly], value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/locodeck.c"
    entries:
      - {name: bcDWM1000, type: uint8, flags: [core, readonly], value: 1}
      - {name: bcLoco, type: uint8, flags: [core, readonly]}
  - group: loco
    source: "[FW] src/deck/drivers/src/locodeck.c"
    entries:
      - {name: mode, type: uint8, flags: [core]}
      - {name: fwdToEstimator, type: uint8, flags: [core], value: 1}
  - group: tdoa2
    source: "[FW] src/deck/drivers/src/lpsTdoa2Tag.c"
    entries:
      - {name: stddev, type: float, value: 0.15}
  - group: tdoa3
    source: "[FW] src/deck/drivers/src/lpsTdoa3Tag.c"
    entries:
      - {name: stddev, type: float, value: 0.15}
  - group: deck
    source: "[FW] src/deck/drivers/src/multiranger.c"
    entries:
      - {name: bcMultiranger, type: uint8, flags: [core, readonly], value: 0}
  - group: multiranger
    source: "[FW] src/deck/drivers/src/multiranger.c"
    entries:
      - {name: filterMask, type: uint16}
  - group: deck
    source: "[FW] src/deck/drivers/src/oa.c"
    entries:
      - {name: bcOA, type: uint8, flags: [readonly], value: 0}
  - group: radiotest
    source: "[FW] src/deck/drivers/src/test/radiotest.c"
    entries:
      - {name: channel, type: uint8, value: 80}
      - {name: power, type: int8, value: -16}
      - {name: contwave, type: uint8, value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/usddeck.c"
    entries:
      - {name: bcUSD, type: uint8, flags: [core, readonly], value: 0}
  - group: usd
    source: "[FW] src/deck/drivers/src/usddeck.c"
    entries:
      - {name: canLog, type: uint8, flags: [core, readonly], value: 0}
      - {name: logging, type: uint8, flags: [core]}
  - group: deck
    source: "[FW] src/deck/drivers/src/zranger.c"
    entries:
      - {name: bcZRanger, type: uint8, flags: [core, readonly], value: 0}
  - group: deck
    source: "[FW] src/deck/drivers/src/zranger2.c"
    entries:
      - {name: bcZRanger2, type: uint8, flags: [core, readonly], value: 0}
  - group: led
    source: "[FW] src/drivers/src/led.c"
    entries:
      - {name: bitmask, type: uint8}
  - group: motorPowerSet
    source: "[FW] src/drivers/src/motors.c"
    entries:
      - {name: enable, type: uint8, flags: [core], value: 0}
      - {name: m1, type: uint16, flags: [core]}
      - {name: m2, type: uint16, flags: [core]}
      - {name: m3, type: uint16, flags: [core]}
      - {name: m4, type: uint16, flags: [core]}
  - group: pm
    source: "[FW] src/hal/src/pm_stm32f4.c"
    entries:
      - {name: lowVoltage, type: float, flags: [core, persistent], value: 3.2}
      - {name: criticalLowVoltage, type: float, flags: [core, persistent], value: 3.0}
  - group: imu_sensors
    source: "[FW] src/hal/src/sensors_bmi088_bmp3xx.c"
    entries:
      - {name: BMP3XX, type: uint8, flags: [readonly], value: 0}
      - {name: imuPhi, type: float, flags: [persistent]}
      - {name: imuTheta, type: float, flags: [persistent]}
      - {name: imuPsi, type: float, flags: [persistent]}
  - group: imu_sensors
    source: "[FW] src/hal/src/sensors_mpu9250_lps25h.c"
    entries:
      - {name: AK8963, type: uint8, flags: [readonly], value: 0}
      - {name: LPS25H, type: uint8, flags: [readonly], value: 0}
  - group: imu_tests
    source: "[FW] src/hal/src/sensors_mpu9250_lps25h.c"
    entries:
      - {name: MPU6500, type: uint8, flags: [readonly], value: 0}
      - {name: AK8963, type: uint8, flags: [readonly], value: 0}
      - {name: LPS25H, type: uint8, flags: [readonly], value: 0}
      - {name: imuPhi, type: float, flags: [persistent]}
      - {name: imuTheta, type: float, flags: [persistent]}
      - {name: imuPsi, type: float, flags: [persistent]}
  - group: system
    source: "[FW] src/hal/src/storage.c"
    entries:
      - {name: storageStats, type: uint8}
      - {name: storageReformat, type: uint8}
  - group: syslink
    source: "[FW] src/hal/src/syslink.c"
    entries:
      - {name: probe, type: uint8}
  - group: usec
    source: "[FW] src/hal/src/usec_time.c"
    entries:
      - {name: reset, type: uint8, value: 0}
  - group: colAv
    source: "[FW] src/modules/src/collision_avoidance.c"
    entries:
      - {name: enable, type: uint8, flags: [core], value: 0}
      - {name: ellipsoidX, type: float, flags: [core]}
      - {name: ellipsoidY, type: float, flags: [core]}
      - {name: ellipsoidZ, type: float, flags: [core]}
      - {name: bboxMinX, type: float}
      - {name: bboxMinY, type: float}
      - {name: bboxMinZ, type: float}
      - {name: bboxMaxX, type: float}
      - {name: bboxMaxY, type: float}
      - {name: bboxMaxZ, type: float}
      - {name: horizon, type: float, value: 1.0}
      - {name: maxSpeed, type: float, value: 0.5}
      - {name: sidestepThrsh, type: float, value: 0.25}
      - {name: maxPeerLocAge, type: int32, value: 5000}
      - {name: vorTol, type: float, value: 1.0e-05}
      - {name: vorIters, type: int32, value: 100}
  - group: commander
    source: "[FW] src/modules/src/commander.c"
    entries:
      - {name: enHighLevel, type: uint8, flags: [core]}
  - group: pid_attitude
    source: "[FW] src/modules/src/controller/attitude_pid_controller.c"
    entries:
      - {name: roll_kp, type: float, flags: [persistent]}
      - {name: roll_ki, type: float, flags: [persistent]}
      - {name: roll_kd, type: float, flags: [persistent]}
      - {name: roll_kff, type: float, flags: [persistent]}
      - {name: pitch_kp, type: float, flags: [persistent]}
      - {name: pitch_ki, type: float, flags: [persistent]}
      - {name: pitch_kd, type: float, flags: [persistent]}
      - {name: pitch_kff, type: float, flags: [persistent]}
      - {name: yaw_kp, type: float, flags: [persistent]}
      - {name: yaw_ki, type: float, flags: [persistent]}
      - {name: yaw_kd, type: float, flags: [persistent]}
      - {name: yaw_kff, type: float, flags: [persistent]}
      - {name: yawMaxDelta, type: float, flags: [persistent]}
      - {name: attFiltEn, type: int8, flags: [persistent]}
      - {name: attFiltCut, type: float, flags: [persistent]}
  - group: pid_rate
    source: "[FW] src/modules/src/controller/attitude_pid_controller.c"
    entries:
      - {name: roll_kp, type: float, flags: [persistent]}
      - {name: roll_ki, type: float, flags: [persistent]}
      - {name: roll_kd, type: float, flags: [persistent]}
      - {name: roll_kff, type: float, flags: [persistent]}
      - {name: pitch_kp, type: float, flags: [persistent]}
      - {name: pitch_ki, type: float, flags: [persistent]}
      - {name: pitch_kd, type: float, flags: [persistent]}
      - {name: pitch_kff, type: float, flags: [persistent]}
      - {name: yaw_kp, type: float, flags: [persistent]}
      - {name: yaw_ki, type: float, flags: [persistent]}
      - {name: yaw_kd, type: float, flags: [persistent]}
      - {name: yaw_kff, type: float, flags: [persistent]}
      - {name: rateFiltEn, type: int8, flags: [persistent]}
      - {name: omxFiltCut, type: float, flags: [persistent]}
      - {name: omyFiltCut, type: float, flags: [persistent]}
      - {name: omzFiltCut, type: float, flags: [persistent]}
  - group: ctrlAtt
    source: "[FW] src/modules/src/controller/controller_brescianini.c"
    entries:
      - {name: tau_xy, type: float, value: 0.3}
      - {name: zeta_xy, type: float, value: 0.85}
      - {name: tau_z, type: float, value: 0.3}
      - {name: zeta_z, type: float, value: 0.85}
      - {name: tau_rp, type: float, value: 0.25}
      - {name: mixing_factor, type: float, value: 1.0}
      - {name: coll_fairness, type: float, value: 0.25}
  - group: ctrlINDI
    source: "[FW] src/modules/src/controller/controller_indi.c"
    entries:
      - {name: thrust_threshold, type: float, value: 300.0}
      - {name: bound_ctrl_input, type: float, value: 32000.0}
      - {name: g1_p, type: float}
      - {name: g1_q, type: float}
      - {name: g1_r, type: float}
      - {name: g2, type: float}
      - {name: ref_err_p, type: float}
      - {name: ref_err_q, type: float}
      - {name: ref_err_r, type: float}
      - {name: ref_rate_p, type: float}
      - {name: ref_rate_q, type: float}
      - {name: ref_rate_r, type: float}
      - {name: act_dyn_p, type: float}
      - {name: act_dyn_q, type: float}
      - {name: act_dyn_r, type: float}
      - {name: filt_cutoff, type: float}
      - {name: filt_cutoff_r, type: float}
      - {name: outerLoopActive, type: uint8, value: 1}
  - group: ctrlLee
    source: "[FW] src/modules/src/controller/controller_lee.c"
    entries:
      - {name: KR_x, type: float}
      - {name: KR_y, type: float}
      - {name: KR_z, type: float}
      - {name: KI_x, type: float}
      - {name: KI_y, type: float}
      - {name: KI_z, type: float}
      - {name: Kw_x, type: float}
      - {name: Kw_y, type: float}
      - {name: Kw_z, type: float}
      - {name: J_x, type: float}
      - {name: J_y, type: float}
      - {name: J_z, type: float}
      - {name: Kpos_Px, type: float}
      - {name: Kpos_Py, type: float}
      - {name: Kpos_Pz, type: float}
      - {name: Kpos_P_limit, type: float, value: 100}
      - {name: Kpos_Dx, type: float}
      - {name: Kpos_Dy, type: float}
      - {name: Kpos_Dz, type: float}
      - {name: Kpos_D_limit, type: float, value: 100}
      - {name: Kpos_Ix, type: float}
      - {name: Kpos_Iy, type: float}
      - {name: Kpos_Iz, type: float}
      - {name: Kpos_I_limit, type: float, value: 2}
      - {name: mass, type: float}
  - group: ctrlMel
    source: "[FW] src/modules/src/controller/controller_mellinger.c"
    entries:
      - {name: kp_xy, type: float, flags: [core, persistent]}
      - {name: kd_xy, type: float, flags: [core, persistent]}
      - {name: ki_xy, type: float, flags: [core, persistent]}
      - {name: i_range_xy, type: float, flags: [persistent]}
      - {name: kp_z, type: float, flags: [core, persistent]}
      - {name: kd_z, type: float, flags: [core, persistent]}
      - {name: ki_z, type: float, flags: [core, persistent]}
      - {name: i_range_z, type: float, flags: [persistent]}
      - {name: mass, type: float, flags: [core, persistent]}
      - {name: massThrust, type: float, flags: [core, persistent]}
      - {name: kR_xy, type: float, flags: [core, persistent]}
      - {name: kR_z, type: float, flags: [core, persistent]}
      - {name: kw_xy, type: float, flags: [core, persistent]}
      - {name: kw_z, type: float, flags: [core, persistent]}
      - {name: ki_m_xy, type: float, flags: [core, persistent]}
      - {name: ki_m_z, type: float, flags: [core, persistent]}
      - {name: kd_omega_rp, type: float, flags: [core, persistent]}
      - {name: i_range_m_xy, type: float, flags: [persistent]}
      - {name: i_range_m_z, type: float, flags: [persistent]}
  - group: posCtrlIndi
    source: "[FW] src/modules/src/controller/position_controller_indi.c"
    entries:
      - {name: K_xi_x, type: float, value: 1.0}
      - {name: K_xi_y, type: float, value: 1.0}
      - {name: K_xi_z, type: float, value: 1.0}
      - {name: K_dxi_x, type: float, value: 5.0}
      - {name: K_dxi_y, type: float, value: 5.0}
      - {name: K_dxi_z, type: float, value: 5.0}
      - {name: pq_clamping, type: float, value: 10.0}
  - group: velCtlPid
    source: "[FW] src/modules/src/controller/position_controller_pid.c"
    entries:
      - {name: vxKp, type: float, flags: [persistent]}
      - {name: vxKi, type: float, flags: [persistent]}
      - {name: vxKd, type: float, flags: [persistent]}
      - {name: vxKFF, type: float, flags: [persistent]}
      - {name: vyKp, type: float, flags: [persistent]}
      - {name: vyKi, type: float, flags: [persistent]}
      - {name: vyKd, type: float, flags: [persistent]}
      - {name: vyKFF, type: float, flags: [persistent]}
      - {name: vzKp, type: float, flags: [persistent]}
      - {name: vzKi, type: float, flags: [persistent]}
      - {name: vzKd, type: float, flags: [persistent]}
      - {name: vzKFF, type: float, flags: [persistent]}
  - group: posCtlPid
    source: "[FW] src/modules/src/controller/position_controller_pid.c"
    entries:
      - {name: xKp, type: float, flags: [persistent]}
      - {name: xKi, type: float, flags: [persistent]}
      - {name: xKd, type: float, flags: [persistent]}
      - {name: xKff, type: float, flags: [persistent]}
      - {name: yKp, type: float, flags: [persistent]}
      - {name: yKi, type: float, flags: [persistent]}
      - {name: yKd, type: float, flags: [persistent]}
      - {name: yKff, type: float, flags: [persistent]}
      - {name: zKp, type: float, flags: [persistent]}
      - {name: zKi, type: float, flags: [persistent]}
      - {name: zKd, type: float, flags: [persistent]}
      - {name: zKff, type: float, flags: [persistent]}
      - {name: thrustBase, type: uint16, flags: [persistent]}
      - {name: thrustMin, type: uint16, flags: [persistent]}
      - {name: rLimit, type: float, flags: [persistent]}
      - {name: pLimit, type: float, flags: [persistent]}
      - {name: xVelMax, type: float, flags: [persistent]}
      - {name: yVelMax, type: float, flags: [persistent]}
      - {name: zVelMax, type: float, flags: [persistent]}
  - group: cppm
    source: "[FW] src/modules/src/crtp_commander_generic.c"
    entries:
      - {name: rateRoll, type: float, flags: [persistent], value: 720.0}
      - {name: ratePitch, type: float, flags: [persistent], value: 720.0}
      - {name: angPitch, type: float, flags: [persistent], value: 50.0}
      - {name: angRoll, type: float, flags: [persistent], value: 50.0}
      - {name: rateYaw, type: float, flags: [persistent], value: 400.0}
  - group: hlCommander
    source: "[FW] src/modules/src/crtp_commander_high_level.c"
    entries:
      - {name: vtoff, type: float, flags: [core], value: 0.5}
      - {name: vland, type: float, flags: [core], value: 0.5}
      - {name: groupmask, type: uint8, flags: [core]}
  - group: flightmode
    source: "[FW] src/modules/src/crtp_commander_rpyt.c"
    entries:
      - {name: althold, type: uint8, flags: [core], value: 0}
      - {name: poshold, type: uint8, flags: [core], value: 0}
      - {name: posSet, type: uint8, flags: [core], value: 0}
      - {name: yawMode, type: uint8}
      - {name: stabModeRoll, type: uint8, flags: [core]}
      - {name: stabModePitch, type: uint8, flags: [core]}
      - {name: stabModeYaw, type: uint8, flags: [core]}
  - group: locSrv
    source: "[FW] src/modules/src/crtp_localization_service.c"
    entries:
      - {name: enRangeStreamFP32, type: uint8, flags: [core], value: 0}
      - {name: enLhAngleStream, type: uint8, flags: [core], value: 0}
      - {name: enLhMtchStm, type: uint8, flags: [core], value: 0}
      - {name: maxTimeLhMtchStm, type: uint8, flags: [core], value: 25}
      - {name: minBsLhMtchStm, type: uint8, flags: [core], value: 2}
      - {name: extPosStdDev, type: float, flags: [core]}
      - {name: extQuatStdDev, type: float, flags: [core], value: 0.0045}
  - group: crtpsrv
    source: "[FW] src/modules/src/crtpservice.c"
    entries:
      - {name: echoDelay, type: uint16, value: 0}
  - group: kalman
    source: "[FW] src/modules/src/estimator/estimator_kalman.c"
    entries:
      - {name: resetEstimation, type: uint8, flags: [core]}
      - {name: robustTdoa, type: uint8, flags: [core], value: 0}
      - {name: robustTwr, type: uint8, flags: [core], value: 0}
      - {name: pNAcc_xy, type: float, flags: [core, persistent], value: 0.5}
      - {name: pNAcc_z, type: float, flags: [core, persistent], value: 1.0}
      - {name: pNVel, type: float, flags: [core, persistent], value: 0.0}
      - {name: pNPos, type: float, flags: [core, persistent], value: 0.0}
      - {name: pNAtt, type: float, flags: [core, persistent], value: 0.0}
      - {name: mNBaro, type: float, flags: [core, persistent], value: 2.0}
      - {name: mNGyro_rollpitch, type: float, flags: [core, persistent], value: 0.1}
      - {name: mNGyro_yaw, type: float, flags: [core, persistent], value: 0.1}
      - {name: initialX, type: float, flags: [core]}
      - {name: initialY, type: float, flags: [core]}
      - {name: initialZ, type: float, flags: [core]}
      - {name: initialYaw, type: float, flags: [core]}
      - {name: dragB_x, type: float, flags: [core, persistent]}
      - {name: dragB_y, type: float, flags: [core, persistent]}
      - {name: dragB_z, type: float, flags: [core, persistent]}
      - {name: cop_x, type: float, flags: [core, persistent]}
      - {name: cop_y, type: float, flags: [core, persistent]}
      - {name: cop_z, type: float, flags: [core, persistent]}
  - group: posEstAlt
    source: "[FW] src/modules/src/estimator/position_estimator_altitude.c"
    entries:
      - {name: estAlphaAsl, type: float, flags: [core, persistent], value: 0.9}
      - {name: estAlphaZr, type: float, flags: [core, persistent], value: 0.9}
      - {name: velFactor, type: float, flags: [persistent], value: 1.0}
      - {name: velZAlpha, type: float, flags: [persistent], value: 0.995}
      - {name: vAccDeadband, type: float, flags: [core, persistent], value: 0.04}
  - group: health
    source: "[FW] src/modules/src/health.c"
    entries:
      - {name: startPropTest, type: uint8, flags: [core], value: 0}
      - {name: startBatTest, type: uint8, flags: [core], value: 0}
      - {name: propTestThreshold, type: float, flags: [core, persistent]}
      - {name: propTestThresholdL, type: float, flags: [core, persistent]}
      - {name: propTestPWMRatio, type: uint16, flags: [core, persistent]}
      - {name: batTestPWMRatio, type: uint16, flags: [core, persistent]}
  - group: flowdeck
    source: "[FW] src/modules/src/kalman_core/mm_flow.c"
    entries:
      - {name: flowdeckPos_x, type: float, flags: [core, persistent]}
      - {name: flowdeckPos_y, type: float, flags: [core, persistent]}
      - {name: flowdeckPos_z, type: float, flags: [core, persistent]}
  - group: kalman
    source: "[FW] src/modules/src/kalman_supervisor.c"
    entries:
      - {name: maxPos, type: float, flags: [core], value: 100}
      - {name: maxVel, type: float, flags: [core], value: 10}
  - group: led_deck_ctrl
    source: "[FW] src/modules/src/led_deck_controller.c"
    entries:
      - {name: rgb888, type: uint32, value: 0}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_core.c"
    entries:
      - {name: method, type: uint8, flags: [core], value: 0}
      - {name: bsCalibReset, type: uint8, flags: [core]}
      - {name: systemType, type: uint8, flags: [core]}
      - {name: bsAvailable, type: uint16, flags: [core, readonly]}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_position_est.c"
    entries:
      - {name: sweepStd, type: float, flags: [core], value: 0.0004}
      - {name: sweepStd2, type: float, flags: [core], value: 0.001}
      - {name: fwdToEstimator, type: uint8, flags: [core], value: 1}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_throttle.c"
    entries:
      - {name: lh2maxRate, type: uint16, value: 50}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_transmit.c"
    entries:
      - {name: enLhRawStream, type: uint8, value: 0}
  - group: memTst
    source: "[FW] src/modules/src/mem.c"
    entries:
      - {name: resetW, type: uint8, value: 0}
  - group: powerDist
    source: "[FW] src/modules/src/power_distribution_quadrotor.c"
    entries:
      - {name: idleThrust, type: uint32, flags: [core, persistent]}
  - group: sensfusion6
    source: "[FW] src/modules/src/sensfusion6.c"
    entries:
      - {name: kp, type: float, flags: [core, persistent], value: 0.4}
      - {name: ki, type: float, flags: [core, persistent], value: 0.001}
      - {name: baseZacc, type: float, value: 1.0}
  - group: sound
    source: "[FW] src/modules/src/sound_cf2.c"
    entries:
      - {name: effect, type: uint8, flags: [core, persistent], value: 0}
      - {name: neffect, type: uint32, flags: [core, readonly], value: 0}
      - {name: freq, type: uint16, flags: [core], value: 4000}
  - group: stabilizer
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: estimator, type: uint8, flags: [core]}
      - {name: controller, type: uint8, flags: [core]}
  - group: stabilizer
    source: "[FW] src/modules/src/supervisor.c"
    entries:
      - {name: stop, type: uint8, flags: [core]}
  - group: supervisor
    source: "[FW] src/modules/src/supervisor.c"
    entries:
      - {name: infdmp, type: uint8}
      - {name: prefltTimeout, type: uint16, flags: [persistent], value: 30000}
      - {name: landedTimeout, type: uint16, flags: [persistent]}
      - {name: tmblChckEn, type: uint8, flags: [persistent]}
      - {name: spinupTimeout, type: uint16, flags: [persistent], value: 2000}
      - {name: crashDetectGs, type: float, flags: [persistent]}
  - group: system
    source: "[FW] src/modules/src/sysload.c"
    entries:
      - {name: taskDump, type: uint8, flags: [core], value: 0}
  - group: cpu
    source: "[FW] src/modules/src/system.c"
    entries:
      - {name: flash, type: uint16, flags: [core, readonly], value: 1024}
      - {name: id0, type: uint32, flags: [core, readonly], value: 2555960}
      - {name: id1, type: uint32, flags: [core, readonly], value: 1296781315}
      - {name: id2, type: uint32, flags: [core, readonly], value: 540422707}
  - group: system
    source: "[FW] src/modules/src/system.c"
    entries:
      - {name: selftestPassed, type: int8, flags: [core, readonly], value: 1}
      - {name: assertInfo, type: uint8, value: 0}
      - {name: testLogParam, type: uint8}
      - {name: doAssert, type: uint8}
  - group: tdoaEngine
    source: "[FW] src/modules/src/tdoaEngineInstance.c"
    entries:
      - {name: logId, type: uint8, flags: [core]}
      - {name: logOthrId, type: uint8, flags: [core]}
      - {name: matchAlgo, type: uint8}
logs:
  - group: activeMarker
    source: "[FW] src/deck/drivers/src/activeMarkerDeck.c"
    entries:
      - {name: btSns, type: uint8}
      - {name: i2cOk, type: uint8}
  - group: bcCam
    source: "[FW] src/deck/drivers/src/bccam_deck.c"
    entries:
      - {name: driverState, type: uint8}
      - {name: linkState, type: uint8}
      - {name: payload, type: uint16}
      - {name: rxFrames, type: uint16}
      - {name: txFrames, type: uint16}
      - {name: rxBytes, type: uint16}
      - {name: txBytes, type: uint16}
      - {name: crcErrors, type: uint16}
      - {name: faults, type: uint16}
      - {name: txCredit, type: uint8}
      - {name: rxSlots, type: uint8}
      - {name: txFlushes, type: uint16}
      - {name: lastErr, type: int32}
      - {name: controlDone, type: uint8}
      - {name: schemaCount, type: uint8}
  - group: colorLedBot
    source: "[FW] src/deck/drivers/src/color_led_deck.c"
    entries:
      - {name: deckTemp, type: uint8}
      - {name: throttlePct, type: uint8}
      - {name: ledCurR, type: uint16}
      - {name: ledCurG, type: uint16}
      - {name: ledCurB, type: uint16}
      - {name: ledCurW, type: uint16}
  - group: colorLedTop
    source: "[FW] src/deck/drivers/src/color_led_deck.c"
    entries:
      - {name: deckTemp, type: uint8}
      - {name: throttlePct, type: uint8}
      - {name: ledCurR, type: uint16}
      - {name: ledCurG, type: uint16}
      - {name: ledCurB, type: uint16}
      - {name: ledCurW, type: uint16}
  - group: motion
    source: "[FW] src/deck/drivers/src/flowdeck_v1v2.c"
    entries:
      - {name: motion, type: uint8}
      - {name: deltaX, type: int16}
      - {name: deltaY, type: int16}
      - {name: shutter, type: uint16}
      - {name: maxRaw, type: uint8}
      - {name: minRaw, type: uint8}
      - {name: Rawsum, type: uint8}
      - {name: outlierCount, type: uint8}
      - {name: squal, type: uint8}
      - {name: std, type: float}
  - group: ring
    source: "[FW] src/deck/drivers/src/ledring12.c"
    entries:
      - {name: fadeTime, type: float}
  - group: deckStatus
    source: "[FW] src/deck/drivers/src/lighthouse.c"
    entries:
      - {name: bcLighthouse4, type: uint8}
  - group: deckStatus
    source: "[FW] src/deck/drivers/src/locodeck.c"
    entries:
      - {name: bcLoco, type: uint8, feed: constant, value: 1}
  - group: ranging
    source: "[FW] src/deck/drivers/src/locodeck.c"
    entries:
      - {name: state, type: uint16, feed: anchor_state}
  - group: loco
    source: "[FW] src/deck/drivers/src/locodeck.c"
    entries:
      - {name: mode, type: uint8, flags: [core], feed: loco_mode}
  - group: tdoa2
    source: "[FW] src/deck/drivers/src/lpsTdoa2Tag.c"
    entries:
      - {name: cc0, type: float}
      - {name: cc1, type: float}
      - {name: cc2, type: float}
      - {name: cc3, type: float}
      - {name: cc4, type: float}
      - {name: cc5, type: float}
      - {name: cc6, type: float}
      - {name: cc7, type: float}
  - group: twr
    source: "[FW] src/deck/drivers/src/lpsTwrTag.c"
    entries:
      - {name: rangingSuccessRate0, type: uint8}
      - {name: rangingPerSec0, type: uint8}
      - {name: rangingSuccessRate1, type: uint8}
      - {name: rangingPerSec1, type: uint8}
      - {name: rangingSuccessRate2, type: uint8}
      - {name: rangingPerSec2, type: uint8}
      - {name: rangingSuccessRate3, type: uint8}
      - {name: rangingPerSec3, type: uint8}
      - {name: rangingSuccessRate4, type: uint8}
      - {name: rangingPerSec4, type: uint8}
      - {name: rangingSuccessRate5, type: uint8}
      - {name: rangingPerSec5, type: uint8}
      - {name: rangingSuccessRate6, type: uint8}
      - {name: rangingPerSec6, type: uint8}
      - {name: rangingSuccessRate7, type: uint8}
      - {name: rangingPerSec7, type: uint8}
  - group: ranging
    source: "[FW] src/deck/drivers/src/lpsTwrTag.c"
    entries:
      - {name: distance0, type: float, feed: "anchor_distance[0]"}
      - {name: distance1, type: float, feed: "anchor_distance[1]"}
      - {name: distance2, type: float, feed: "anchor_distance[2]"}
      - {name: distance3, type: float, feed: "anchor_distance[3]"}
      - {name: distance4, type: float, feed: "anchor_distance[4]"}
      - {name: distance5, type: float, feed: "anchor_distance[5]"}
      - {name: distance6, type: float, feed: "anchor_distance[6]"}
      - {name: distance7, type: float, feed: "anchor_distance[7]"}
      - {name: pressure0, type: float}
      - {name: pressure1, type: float}
      - {name: pressure2, type: float}
      - {name: pressure3, type: float}
      - {name: pressure4, type: float}
      - {name: pressure5, type: float}
      - {name: pressure6, type: float}
      - {name: pressure7, type: float}
  - group: oa
    source: "[FW] src/deck/drivers/src/oa.c"
    entries:
      - {name: front, type: uint16}
      - {name: back, type: uint16}
      - {name: up, type: uint16}
      - {name: left, type: uint16}
      - {name: right, type: uint16}
  - group: rpm
    source: "[FW] src/deck/drivers/src/rpm.c"
    entries:
      - {name: m1, type: uint16}
      - {name: m2, type: uint16}
      - {name: m3, type: uint16}
      - {name: m4, type: uint16}
  - group: motor
    source: "[FW] src/drivers/src/motors.c"
    entries:
      - {name: m1, type: uint16, flags: [core], feed: "motor_cmd[0]"}
      - {name: m2, type: uint16, flags: [core], feed: "motor_cmd[1]"}
      - {name: m3, type: uint16, flags: [core], feed: "motor_cmd[2]"}
      - {name: m4, type: uint16, flags: [core], feed: "motor_cmd[3]"}
  - group: pm
    source: "[FW] src/hal/src/pm_stm32f4.c"
    entries:
      - {name: vbat, type: float, flags: [core], feed: vbat}
      - {name: vbatMV, type: uint16, feed: vbat, scale: 1000.0}
      - {name: extVbat, type: float}
      - {name: extVbatMV, type: uint16}
      - {name: extCurr, type: float}
      - {name: chargeCurrent, type: float}
      - {name: state, type: int8, flags: [core], feed: pm_state}
      - {name: batteryLevel, type: uint8, flags: [core]}
  - group: radio
    source: "[FW] src/hal/src/radiolink.c"
    entries:
      - {name: rssi, type: uint8, flags: [core]}
      - {name: isConnected, type: uint8, flags: [core], feed: link_up}
      - {name: numRxBc, type: uint16, flags: [core]}
      - {name: numRxUc, type: uint16, flags: [core]}
  - group: colAv
    source: "[FW] src/modules/src/collision_avoidance.c"
    entries:
      - {name: latency, type: uint32}
  - group: pid_attitude
    source: "[FW] src/modules/src/controller/attitude_pid_controller.c"
    entries:
      - {name: roll_outP, type: float}
      - {name: roll_outI, type: float}
      - {name: roll_outD, type: float}
      - {name: roll_outFF, type: float}
      - {name: pitch_outP, type: float}
      - {name: pitch_outI, type: float}
      - {name: pitch_outD, type: float}
      - {name: pitch_outFF, type: float}
      - {name: yaw_outP, type: float}
      - {name: yaw_outI, type: float}
      - {name: yaw_outD, type: float}
      - {name: yaw_outFF, type: float}
  - group: pid_rate
    source: "[FW] src/modules/src/controller/attitude_pid_controller.c"
    entries:
      - {name: roll_outP, type: float}
      - {name: roll_outI, type: float}
      - {name: roll_outD, type: float}
      - {name: roll_outFF, type: float}
      - {name: pitch_outP, type: float}
      - {name: pitch_outI, type: float}
      - {name: pitch_outD, type: float}
      - {name: pitch_outFF, type: float}
      - {name: yaw_outP, type: float}
      - {name: yaw_outI, type: float}
      - {name: yaw_outD, type: float}
      - {name: yaw_outFF, type: float}
  - group: ctrlINDI
    source: "[FW] src/modules/src/controller/controller_indi.c"
    entries:
      - {name: cmd_thrust, type: float}
      - {name: cmd_roll, type: float}
      - {name: cmd_pitch, type: float}
      - {name: cmd_yaw, type: float}
      - {name: r_roll, type: float}
      - {name: r_pitch, type: float}
      - {name: r_yaw, type: float}
      - {name: u_act_dyn_p, type: float}
      - {name: u_act_dyn_q, type: float}
      - {name: u_act_dyn_r, type: float}
      - {name: du_p, type: float}
      - {name: du_q, type: float}
      - {name: du_r, type: float}
      - {name: ang_accel_ref_p, type: float}
      - {name: ang_accel_ref_q, type: float}
      - {name: ang_accel_ref_r, type: float}
      - {name: uf_p, type: float}
      - {name: uf_q, type: float}
      - {name: uf_r, type: float}
      - {name: Omega_f_p, type: float}
      - {name: Omega_f_q, type: float}
      - {name: Omega_f_r, type: float}
      - {name: n_p, type: float}
      - {name: n_q, type: float}
      - {name: n_r, type: float}
  - group: ctrlLee
    source: "[FW] src/modules/src/controller/controller_lee.c"
    entries:
      - {name: KR_x, type: float}
      - {name: KR_y, type: float}
      - {name: KR_z, type: float}
      - {name: Kw_x, type: float}
      - {name: Kw_y, type: float}
      - {name: Kw_z, type: float}
      - {name: Kpos_Px, type: float}
      - {name: Kpos_Py, type: float}
      - {name: Kpos_Pz, type: float}
      - {name: Kpos_Dx, type: float}
      - {name: Kpos_Dy, type: float}
      - {name: Kpos_Dz, type: float}
      - {name: thrustSi, type: float}
      - {name: torquex, type: float}
      - {name: torquey, type: float}
      - {name: torquez, type: float}
      - {name: rpyx, type: float}
      - {name: rpyy, type: float}
      - {name: rpyz, type: float}
      - {name: rpydx, type: float}
      - {name: rpydy, type: float}
      - {name: rpydz, type: float}
      - {name: error_posx, type: float}
      - {name: error_posy, type: float}
      - {name: error_posz, type: float}
      - {name: error_velx, type: float}
      - {name: error_vely, type: float}
      - {name: error_velz, type: float}
      - {name: omegax, type: float}
      - {name: omegay, type: float}
      - {name: omegaz, type: float}
      - {name: omegarx, type: float}
      - {name: omegary, type: float}
      - {name: omegarz, type: float}
  - group: ctrlMel
    source: "[FW] src/modules/src/controller/controller_mellinger.c"
    entries:
      - {name: cmd_thrust, type: float}
      - {name: cmd_roll, type: float}
      - {name: cmd_pitch, type: float}
      - {name: cmd_yaw, type: float}
      - {name: r_roll, type: float}
      - {name: r_pitch, type: float}
      - {name: r_yaw, type: float}
      - {name: accelz, type: float}
      - {name: zdx, type: float}
      - {name: zdy, type: float}
      - {name: zdz, type: float}
      - {name: i_err_x, type: float}
      - {name: i_err_y, type: float}
      - {name: i_err_z, type: float}
  - group: controller
    source: "[FW] src/modules/src/controller/controller_pid.c"
    entries:
      - {name: cmd_thrust, type: float, feed: thrust_cmd}
      - {name: cmd_roll, type: float}
      - {name: cmd_pitch, type: float}
      - {name: cmd_yaw, type: float}
      - {name: r_roll, type: float}
      - {name: r_pitch, type: float}
      - {name: r_yaw, type: float}
      - {name: accelz, type: float}
      - {name: actuatorThrust, type: float, feed: thrust_cmd}
      - {name: roll, type: float}
      - {name: pitch, type: float}
      - {name: yaw, type: float}
      - {name: rollRate, type: float}
      - {name: pitchRate, type: float}
      - {name: yawRate, type: float}
  - group: posCtrlIndi
    source: "[FW] src/modules/src/controller/position_controller_indi.c"
    entries:
      - {name: posRef_x, type: float}
      - {name: posRef_y, type: float}
      - {name: posRef_z, type: float}
      - {name: velS_x, type: float}
      - {name: velS_y, type: float}
      - {name: velS_z, type: float}
      - {name: velRef_x, type: float}
      - {name: velRef_y, type: float}
      - {name: velRef_z, type: float}
      - {name: angS_roll, type: float}
      - {name: angS_pitch, type: float}
      - {name: angS_yaw, type: float}
      - {name: angF_roll, type: float}
      - {name: angF_pitch, type: float}
      - {name: angF_yaw, type: float}
      - {name: accRef_x, type: float}
      - {name: accRef_y, type: float}
      - {name: accRef_z, type: float}
      - {name: accS_x, type: float}
      - {name: accS_y, type: float}
      - {name: accS_z, type: float}
      - {name: accF_x, type: float}
      - {name: accF_y, type: float}
      - {name: accF_z, type: float}
      - {name: accFT_x, type: float}
      - {name: accFT_y, type: float}
      - {name: accFT_z, type: float}
      - {name: accErr_x, type: float}
      - {name: accErr_y, type: float}
      - {name: accErr_z, type: float}
      - {name: phi_tilde, type: float}
      - {name: theta_tilde, type: float}
      - {name: T_tilde, type: float}
      - {name: T_inner, type: float}
      - {name: T_inner_f, type: float}
      - {name: T_incremented, type: float}
      - {name: cmd_phi, type: float}
      - {name: cmd_theta, type: float}
  - group: posCtl
    source: "[FW] src/modules/src/controller/position_controller_pid.c"
    entries:
      - {name: targetVX, type: float}
      - {name: targetVY, type: float}
      - {name: targetVZ, type: float}
      - {name: targetX, type: float}
      - {name: targetY, type: float}
      - {name: targetZ, type: float}
      - {name: bodyVX, type: float}
      - {name: bodyVY, type: float}
      - {name: bodyX, type: float}
      - {name: bodyY, type: float}
      - {name: Xp, type: float}
      - {name: Xi, type: float}
      - {name: Xd, type: float}
      - {name: Xff, type: float}
      - {name: Yp, type: float}
      - {name: Yi, type: float}
      - {name: Yd, type: float}
      - {name: Yff, type: float}
      - {name: Zp, type: float}
      - {name: Zi, type: float}
      - {name: Zd, type: float}
      - {name: Zff, type: float}
      - {name: VXp, type: float}
      - {name: VXi, type: float}
      - {name: VXd, type: float}
      - {name: VXff, type: float}
      - {name: VYp, type: float}
      - {name: VYi, type: float}
      - {name: VYd, type: float}
      - {name: VYff, type: float}
      - {name: VZp, type: float}
      - {name: VZi, type: float}
      - {name: VZd, type: float}
      - {name: VZff, type: float}
  - group: crtp
    source: "[FW] src/modules/src/crtp.c"
    entries:
      - {name: rxRate, type: uint16}
      - {name: txRate, type: uint16}
  - group: ext_pos
    source: "[FW] src/modules/src/crtp_localization_service.c"
    entries:
      - {name: X, type: float}
      - {name: Y, type: float}
      - {name: Z, type: float}
  - group: locSrv
    source: "[FW] src/modules/src/crtp_localization_service.c"
    entries:
      - {name: x, type: float, flags: [core]}
      - {name: y, type: float, flags: [core]}
      - {name: z, type: float, flags: [core]}
      - {name: qx, type: float, flags: [core]}
      - {name: qy, type: float, flags: [core]}
      - {name: qz, type: float, flags: [core]}
      - {name: qw, type: float, flags: [core]}
  - group: locSrvZ
    source: "[FW] src/modules/src/crtp_localization_service.c"
    entries:
      - {name: tick, type: uint16, flags: [core]}
  - group: kalman
    source: "[FW] src/modules/src/estimator/estimator_kalman.c"
    entries:
      - {name: stateX, type: float, feed: "est_position[0]"}
      - {name: stateY, type: float, feed: "est_position[1]"}
      - {name: stateZ, type: float, feed: "est_position[2]"}
      - {name: statePX, type: float, feed: "est_velocity_body[0]"}
      - {name: statePY, type: float, feed: "est_velocity_body[1]"}
      - {name: statePZ, type: float, feed: "est_velocity_body[2]"}
      - {name: stateD0, type: float}
      - {name: stateD1, type: float}
      - {name: stateD2, type: float}
      - {name: varX, type: float, feed: "kalman_variance[0]"}
      - {name: varY, type: float, feed: "kalman_variance[1]"}
      - {name: varZ, type: float, feed: "kalman_variance[2]"}
      - {name: varPX, type: float, feed: "kalman_variance[0]"}
      - {name: varPY, type: float, feed: "kalman_variance[1]"}
      - {name: varPZ, type: float, feed: "kalman_variance[2]"}
      - {name: varD0, type: float}
      - {name: varD1, type: float}
      - {name: varD2, type: float}
      - {name: q0, type: float, feed: "est_quaternion[3]"}
      - {name: q1, type: float, feed: "est_quaternion[0]"}
      - {name: q2, type: float, feed: "est_quaternion[1]"}
      - {name: q3, type: float, feed: "est_quaternion[2]"}
  - group: outlierf
    source: "[FW] src/modules/src/estimator/estimator_kalman.c"
    entries:
      - {name: lhWin, type: int32}
  - group: posEstAlt
    source: "[FW] src/modules/src/estimator/position_estimator_altitude.c"
    entries:
      - {name: estimatedZ, type: float}
      - {name: estVZ, type: float}
      - {name: velocityZ, type: float}
  - group: health
    source: "[FW] src/modules/src/health.c"
    entries:
      - {name: motorVarXM1, type: float}
      - {name: motorVarYM1, type: float}
      - {name: motorVarXM2, type: float}
      - {name: motorVarYM2, type: float}
      - {name: motorVarXM3, type: float}
      - {name: motorVarYM3, type: float}
      - {name: motorVarXM4, type: float}
      - {name: motorVarYM4, type: float}
      - {name: motorPass, type: uint8, flags: [core]}
      - {name: batterySag, type: float}
      - {name: batteryPass, type: uint8, flags: [core]}
      - {name: motorTestCount, type: uint16}
  - group: kalman_pred
    source: "[FW] src/modules/src/kalman_core/mm_flow.c"
    entries:
      - {name: predNX, type: float}
      - {name: predNY, type: float}
      - {name: measNX, type: float}
      - {name: measNY, type: float}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_core.c"
    entries:
      - {name: validAngles, type: uint8}
      - {name: rawAngle0x, type: float}
      - {name: rawAngle0y, type: float}
      - {name: rawAngle1x, type: float}
      - {name: rawAngle1y, type: float}
      - {name: angle0x, type: float}
      - {name: angle0y, type: float}
      - {name: angle1x, type: float}
      - {name: angle1y, type: float}
      - {name: angle0x_1, type: float}
      - {name: angle0y_1, type: float}
      - {name: angle1x_1, type: float}
      - {name: angle1y_1, type: float}
      - {name: angle0x_2, type: float}
      - {name: angle0y_2, type: float}
      - {name: angle1x_2, type: float}
      - {name: angle1y_2, type: float}
      - {name: angle0x_3, type: float}
      - {name: angle0y_3, type: float}
      - {name: angle1x_3, type: float}
      - {name: angle1y_3, type: float}
      - {name: rawAngle0xlh2, type: float}
      - {name: rawAngle0ylh2, type: float}
      - {name: rawAngle1xlh2, type: float}
      - {name: rawAngle1ylh2, type: float}
      - {name: angle0x_0lh2, type: float}
      - {name: angle0y_0lh2, type: float}
      - {name: angle1x_0lh2, type: float}
      - {name: angle1y_0lh2, type: float}
      - {name: width0, type: uint16}
      - {name: width1, type: uint16}
      - {name: width2, type: uint16}
      - {name: width3, type: uint16}
      - {name: comSync, type: uint8}
      - {name: bsAvailable, type: uint16, flags: [core]}
      - {name: bsReceive, type: uint16, flags: [core]}
      - {name: bsActive, type: uint16, flags: [core]}
      - {name: bsCalUd, type: uint16, flags: [core]}
      - {name: bsCalCon, type: uint16, flags: [core]}
      - {name: status, type: uint8, flags: [core]}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_position_est.c"
    entries:
      - {name: x, type: float, flags: [core]}
      - {name: y, type: float, flags: [core]}
      - {name: z, type: float, flags: [core]}
      - {name: delta, type: float}
      - {name: bsGeoVal, type: uint16, flags: [core]}
      - {name: bsCalVal, type: uint16, flags: [core]}
  - group: lighthouse
    source: "[FW] src/modules/src/lighthouse/lighthouse_throttle.c"
    entries:
      - {name: disProb, type: float}
  - group: memTst
    source: "[FW] src/modules/src/mem.c"
    entries:
      - {name: errCntW, type: uint32, feed: mem_tester_write_errors}
  - group: DTR_P2P
    source: "[FW] src/modules/src/p2pDTR/token_ring.c"
    entries:
      - {name: rx_state, type: uint8}
      - {name: tx_state, type: uint8}
  - group: range
    source: "[FW] src/modules/src/range.c"
    entries:
      - {name: front, type: uint16, flags: [core]}
      - {name: back, type: uint16, flags: [core]}
      - {name: up, type: uint16, flags: [core]}
      - {name: left, type: uint16, flags: [core]}
      - {name: right, type: uint16, flags: [core]}
      - {name: zrange, type: uint16, flags: [core]}
  - group: sensfusion6
    source: "[FW] src/modules/src/sensfusion6.c"
    entries:
      - {name: qw, type: float}
      - {name: qx, type: float}
      - {name: qy, type: float}
      - {name: qz, type: float}
      - {name: gravityX, type: float}
      - {name: gravityY, type: float}
      - {name: gravityZ, type: float}
      - {name: accZbase, type: float}
      - {name: isInit, type: uint8}
      - {name: isCalibrated, type: uint8}
  - group: ctrltarget
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: float, flags: [core]}
      - {name: y, type: float, flags: [core]}
      - {name: z, type: float, flags: [core]}
      - {name: vx, type: float, flags: [core]}
      - {name: vy, type: float, flags: [core]}
      - {name: vz, type: float, flags: [core]}
      - {name: ax, type: float, flags: [core]}
      - {name: ay, type: float, flags: [core]}
      - {name: az, type: float, flags: [core]}
      - {name: roll, type: float, flags: [core]}
      - {name: pitch, type: float, flags: [core]}
      - {name: yaw, type: float, flags: [core]}
      - {name: thrust, type: float, flags: [core]}
      - {name: mode_x, type: uint8}
      - {name: mode_y, type: uint8}
      - {name: mode_z, type: uint8}
      - {name: mode_roll, type: uint8}
      - {name: mode_pitch, type: uint8}
      - {name: mode_yaw, type: uint8}
      - {name: mode_quat, type: uint8}
  - group: ctrltargetZ
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: int16}
      - {name: y, type: int16}
      - {name: z, type: int16}
      - {name: vx, type: int16}
      - {name: vy, type: int16}
      - {name: vz, type: int16}
      - {name: ax, type: int16}
      - {name: ay, type: int16}
      - {name: az, type: int16}
  - group: stabilizer
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: roll, type: float, feed: "est_rpy_deg[0]"}
      - {name: pitch, type: float, feed: "est_rpy_deg[1]"}
      - {name: yaw, type: float, feed: "est_rpy_deg[2]"}
      - {name: thrust, type: float, feed: thrust_cmd}
      - {name: intToOut, type: uint32}
  - group: acc
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: float, flags: [core], feed: "acc_g[0]"}
      - {name: y, type: float, flags: [core], feed: "acc_g[1]"}
      - {name: z, type: float, flags: [core], feed: "acc_g[2]"}
  - group: baro
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: asl, type: float, flags: [core]}
      - {name: temp, type: float}
      - {name: pressure, type: float, flags: [core]}
  - group: gyro
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: float, flags: [core], feed: "gyro_deg[0]"}
      - {name: y, type: float, flags: [core], feed: "gyro_deg[1]"}
      - {name: z, type: float, flags: [core], feed: "gyro_deg[2]"}
  - group: mag
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: float, flags: [core]}
      - {name: y, type: float, flags: [core]}
      - {name: z, type: float, flags: [core]}
  - group: controller
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: ctr_yaw, type: int16}
  - group: stateEstimate
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: float, flags: [core], feed: "est_position[0]"}
      - {name: y, type: float, flags: [core], feed: "est_position[1]"}
      - {name: z, type: float, flags: [core], feed: "est_position[2]"}
      - {name: vx, type: float, flags: [core], feed: "est_velocity[0]"}
      - {name: vy, type: float, flags: [core], feed: "est_velocity[1]"}
      - {name: vz, type: float, flags: [core], feed: "est_velocity[2]"}
      - {name: ax, type: float, flags: [core], feed: "est_acceleration_g[0]"}
      - {name: ay, type: float, flags: [core], feed: "est_acceleration_g[1]"}
      - {name: az, type: float, flags: [core], feed: "est_acceleration_g[2]"}
      - {name: roll, type: float, flags: [core], feed: "est_rpy_deg[0]"}
      - {name: pitch, type: float, flags: [core], feed: "est_rpy_deg[1]"}
      - {name: yaw, type: float, flags: [core], feed: "est_rpy_deg[2]"}
      - {name: qx, type: float, flags: [core], feed: "est_quaternion[0]"}
      - {name: qy, type: float, flags: [core], feed: "est_quaternion[1]"}
      - {name: qz, type: float, flags: [core], feed: "est_quaternion[2]"}
      - {name: qw, type: float, flags: [core], feed: "est_quaternion[3]"}
  - group: stateEstimateZ
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: x, type: int16, feed: "est_position[0]", scale: 1000.0}
      - {name: y, type: int16, feed: "est_position[1]", scale: 1000.0}
      - {name: z, type: int16, feed: "est_position[2]", scale: 1000.0}
      - {name: vx, type: int16, feed: "est_velocity[0]", scale: 1000.0}
      - {name: vy, type: int16, feed: "est_velocity[1]", scale: 1000.0}
      - {name: vz, type: int16, feed: "est_velocity[2]", scale: 1000.0}
      - {name: ax, type: int16, feed: "est_acceleration[0]", scale: 1000.0}
      - {name: ay, type: int16, feed: "est_acceleration[1]", scale: 1000.0}
      - {name: az, type: int16, feed: "est_acceleration[2]", scale: 1000.0}
      - {name: quat, type: uint32, feed: est_quaternion_compressed}
      - {name: rateRoll, type: int16, feed: "gyro_deg[0]", scale: 17.453292519943297}
      - {name: ratePitch, type: int16, feed: "gyro_deg[1]", scale: 17.453292519943297}
      - {name: rateYaw, type: int16, feed: "gyro_deg[2]", scale: 17.453292519943297}
  - group: motor
    source: "[FW] src/modules/src/stabilizer.c"
    entries:
      - {name: m1req, type: int32, feed: "motor_cmd[0]"}
      - {name: m2req, type: int32, feed: "motor_cmd[1]"}
      - {name: m3req, type: int32, feed: "motor_cmd[2]"}
      - {name: m4req, type: int32, feed: "motor_cmd[3]"}
  - group: sys
    source: "[FW] src/modules/src/supervisor.c"
    entries:
      - {name: canfly, type: uint8, flags: [core], feed: "supervisor_flag[3]"}
      - {name: isFlying, type: uint8, flags: [core], feed: "supervisor_flag[4]"}
      - {name: isTumbled, type: uint8, flags: [core], feed: "supervisor_flag[5]"}
  - group: supervisor
    source: "[FW] src/modules/src/supervisor.c"
    entries:
      - {name: info, type: uint16, feed: supervisor_info}
      - {name: accNorm, type: float}
  - group: sys
    source: "[FW] src/modules/src/system.c"
    entries:
      - {name: testLogParam, type: int8}
  - group: tdoaEngine
    source: "[FW] src/modules/src/tdoaEngineInstance.c"
    entries:
      - {name: cc, type: float}
      - {name: tof, type: uint16}
      - {name: tdoa, type: float, feed: logged_tdoa}
