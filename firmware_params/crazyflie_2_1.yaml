# Crazyflie 2.1 with a Loco Positioning deck: physical constants the simulator flies with.
# Every value names its source; [FW] is bitcraze/crazyflie-firmware 2026.08, [HW] the Bitcraze
# datasheets, "derived" a computation from the cited values, "assumed" a modelling choice that
# no Bitcraze document pins down (see crazyflie-facts.md section G).
type: crazyflie_constants
version: '1'
constants:
  mass_kg:
    value: 0.0303
    source: "derived: CF2.1 takeoff weight 27 g [HW crazyflie-2_1 datasheet] + Loco deck 3.3 g [HW loco-deck datasheet]; hover command = m g / (4 * 0.12 N) * 65535 = 40.6k"
  gravity_mps2:
    value: 9.81
    source: "[FW] src/modules/interface/physicalConstants.h GRAVITY_MAGNITUDE"
  arm_length_m:
    value: 0.046
    source: "[FW] src/platform/interface/platform_defaults_cf2.h ARM_LENGTH"
  inertia_kgm2:
    value: [16.571710e-6, 16.655602e-6, 29.261652e-6]
    source: "[FW] src/modules/src/controller/controller_lee.c (Foerster, ETH BA thesis 2015, measured on a CF2.0)"
  thrust_max_n:
    value: 0.12
    source: "[FW] platform_defaults_cf2.h THRUST_MAX for 2.1+ propellers (the default platform setup), per motor"
  thrust_min_n:
    value: 0.012818
    source: "[FW] platform_defaults_cf2.h THRUST_MIN, per motor: a desired thrust below it gives 0"
  thrust_to_torque_m:
    value: 0.0069929
    source: "[FW] platform_defaults_cf2.h THRUST2TORQUE for 2.1+ propellers: yaw torque = thrust * this"
  motor_time_constant_s:
    value: 0.015
    source: "assumed: first-order spin-up of the 7x16 mm coreless motors; Bitcraze publishes no figure"
  linear_drag_nspm:
    value: [0.010, 0.010, 0.012]
    source: "assumed: body-frame linear drag (N per m/s) of a few percent of the weight at 1 m/s; no Bitcraze figure"
  motor_command_max:
    value: 65535
    source: "[FW] src/drivers/src/motors.c: 16-bit motor ratio, UINT16_MAX"
  mixer_int16_limit:
    value: 32767
    source: "[FW] src/modules/src/controller/attitude_pid_controller.c saturateSignedInt16: roll/pitch/yaw actuator commands are int16"
  mellinger_moment_limit:
    value: 32000
    source: "[FW] src/modules/src/controller/controller_mellinger.c: control roll/pitch/yaw clamped to +-32000"
  battery_capacity_ah:
    value: 0.250
    source: "[HW] crazyflie-2_1 datasheet: 250 mAh LiPo"
  battery_hover_current_a:
    value: 2.5
    source: "derived: 250 mAh over the 6 min flight time with the Loco deck [HW loco-deck datasheet]"
  battery_electronics_current_a:
    value: 0.1
    source: "assumed: STM32, nRF51, DWM1000 and sensors drawing about 100 mA with motors off"
  battery_internal_resistance_ohm:
    value: 0.15
    source: "assumed: internal resistance of a small 1S LiPo cell"
  battery_ocv_soc:
    value: [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    source: "assumed: state-of-charge breakpoints of a generic 1S LiPo open-circuit-voltage curve"
  battery_ocv_v:
    value: [3.00, 3.45, 3.60, 3.68, 3.72, 3.76, 3.80, 3.86, 3.93, 4.00, 4.10, 4.20]
    source: "assumed: open-circuit voltage of a generic 1S LiPo at the breakpoints above"
  battery_low_v:
    value: 3.2
    source: "[FW] src/hal/interface/pm.h PM_BAT_LOW_VOLTAGE: pm.state becomes low power below it"
  battery_critical_v:
    value: 3.0
    source: "[FW] src/hal/interface/pm.h PM_BAT_CRITICAL_LOW_VOLTAGE: the firmware shuts down below it"
  rate_main_loop_hz:
    value: 1000
    source: "[FW] src/modules/interface/stabilizer_types.h RATE_MAIN_LOOP"
  rate_attitude_hz:
    value: 500
    source: "[FW] stabilizer_types.h ATTITUDE_RATE"
  rate_position_hz:
    value: 100
    source: "[FW] stabilizer_types.h POSITION_RATE"
  rate_high_level_commander_hz:
    value: 100
    source: "[FW] stabilizer_types.h RATE_HL_COMMANDER"
  rate_supervisor_hz:
    value: 25
    source: "[FW] stabilizer_types.h RATE_SUPERVISOR"
  position_integration_limit:
    value: 5000.0
    source: "[FW] src/utils/interface/pid.h DEFAULT_PID_INTEGRATION_LIMIT (position and velocity PIDs keep the default)"
  attitude_integration_limit_deg:
    value: [20.0, 20.0, 360.0]
    source: "[FW] platform_defaults.h PID_ROLL/PITCH/YAW_INTEGRATION_LIMIT"
  rate_integration_limit_dps:
    value: [33.3, 33.3, 166.7]
    source: "[FW] platform_defaults.h PID_ROLL/PITCH/YAW_RATE_INTEGRATION_LIMIT"
  velocity_limit_overhead:
    value: 1.10
    source: "[FW] src/modules/src/controller/position_controller_pid.c velMaxOverhead"
  roll_pitch_limit_overhead:
    value: 1.10
    source: "[FW] position_controller_pid.c rpLimitOverhead"
  thrust_scale:
    value: 1000.0
    source: "[FW] position_controller_pid.c thrustScale: velocity-z PID output to motor command units"
  min_z_velocity_limit_mps:
    value: 0.5
    source: "[FW] position_controller_pid.c: z position PID output limit is max(zVelMax, 0.5) * 1.1"
  commander_wdt_level_out_s:
    value: 0.5
    source: "[FW] src/modules/interface/commander.h COMMANDER_WDT_TIMEOUT_STABILIZE"
  commander_wdt_shutdown_s:
    value: 2.0
    source: "[FW] commander.h COMMANDER_WDT_TIMEOUT_SHUTDOWN"
  emergency_stop_watchdog_s:
    value: 1.0
    source: "[FW] src/modules/src/supervisor.c DEFAULT_EMERGENCY_STOP_WATCHDOG_TIMEOUT"
  flying_detect_window_s:
    value: 2.0
    source: "[FW] supervisor.c: flying while a motor ran above idle within the last 2000 ms"
  tumble_low_g:
    value: 0.5
    source: "[FW] platform_defaults.h SUPERVISOR_TUMBLE_CHECK_ACCEPTED_TILT: acc.z below 0.5 g ..."
  tumble_low_time_s:
    value: 1.0
    source: "[FW] platform_defaults.h SUPERVISOR_TUMBLE_CHECK_ACCEPTED_TILT_TIME: ... for more than 1000 ms"
  tumble_upside_down_g:
    value: -0.2
    source: "[FW] platform_defaults.h SUPERVISOR_TUMBLE_CHECK_ACCEPTED_UPSIDEDOWN: acc.z below -0.2 g ..."
  tumble_upside_down_time_s:
    value: 0.1
    source: "[FW] platform_defaults.h SUPERVISOR_TUMBLE_CHECK_ACCEPTED_UPSIDEDOWN_TIME: ... for more than 100 ms"
  radio_activity_timeout_s:
    value: 1.0
    source: "[FW] src/hal/src/radiolink.c RADIO_ACTIVITY_TIMEOUT_MS: the link counts as up this long after a packet"
