"""The firmware's 1 kHz stabilizer loop for N drones: controller at its rates, power distribution, physics.

`run_main_loop` advances every drone `n_ticks` main-loop ticks with the setpoint and the state
estimate held fixed (both change at most at 100 Hz, between calls). It is the one compiled hot
path of the simulator: a loop over drones and ticks in machine code, one implementation for any
N. Everything slower (commander, planner, supervisor, estimator) runs in numpy between calls.
"""

from __future__ import annotations

import math

import numpy as np

from firmware_params.param_file import CONTROLLER_MELLINGER
from sim.control_stack.kernel_constants import KernelConstants
from sim.control_stack import setpoint as sp
from sim.jit import borrowed, inlined_kernel, kernel
from sim.control_stack.controller_mellinger import N_MELLINGER_STATE, mellinger_controller
from sim.control_stack.controller_pid import (
    DES_YAW, attitude_controller, position_controller, reset_pid_state, setpoint_yaw, update_desired_yaw,
)
from sim.dynamics import dynamics_step
from sim.control_stack.power_distribution import legacy_mixer


@inlined_kernel
def estimate_rpy_deg(quat: np.ndarray, i: int, out: np.ndarray) -> None:
    """Drone i's roll, pitch, yaw (deg) from quat[i] (xyzw) in the firmware's signs (pitch negated) into out[i]."""
    x, y, z, w = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
    out[i, 0] = math.degrees(math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)))
    out[i, 1] = -math.degrees(math.asin(min(max(2.0 * (w * y - z * x), -1.0), 1.0)))
    out[i, 2] = math.degrees(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


@kernel
def run_main_loop(
    n_ticks: int, tick0: int, modes: np.ndarray, values_sp: np.ndarray, est_pos: np.ndarray, est_vel: np.ndarray,
    est_quat: np.ndarray, pos: np.ndarray, vel: np.ndarray, quat: np.ndarray, omega: np.ndarray,
    motor_thrust: np.ndarray, motor_cmd: np.ndarray, allowed: np.ndarray, control: np.ndarray, integ: np.ndarray,
    prev: np.ndarray, desired: np.ndarray, mel_memory: np.ndarray, prev_modes: np.ndarray,
    controller_type: np.ndarray, values: np.ndarray, gidx_pid: np.ndarray, gidx_mel: np.ndarray, k: KernelConstants,
    specific_force: np.ndarray, acc_sum: np.ndarray, gyro_sum: np.ndarray, last_motor_on: np.ndarray,
    gyro_bias: np.ndarray, est_rpy_fw: np.ndarray, gyro_dps: np.ndarray, lo: int, hi: int,
) -> None:
    """Run drones lo..hi-1 n_ticks main-loop ticks starting at tick number tick0 (array shapes in the module docstrings).

    The estimate's attitude (est_quat (N,4 xyzw)) is converted once per call to the firmware's
    roll/pitch/yaw. Per drone and tick: reset the controller when the setpoint's modes changed,
    run the PID's 100 Hz position loop and 500 Hz attitude loop or the 500 Hz Mellinger
    controller (per controller_type), mix, and step the body. The rate loop reads the body rates
    plus the IMU's current gyro bias gyro_bias (N,3) rad/s (its white noise is left to the 100 Hz
    readings). acc_sum and gyro_sum (N,3) accumulate specific force and body rates for the
    estimator's IMU average; last_motor_on (N,) records the time a motor last ran (flight detection).
    est_rpy_fw (N,3) and gyro_dps (3,) are scratch. The arguments are borrowed (sim.jit.borrowed)
    for the helpers every tick inlines.
    """
    modes, values_sp, est_pos, est_vel = borrowed(modes), borrowed(values_sp), borrowed(est_pos), borrowed(est_vel)
    est_quat, pos, vel, quat, omega = borrowed(est_quat), borrowed(pos), borrowed(vel), borrowed(quat), borrowed(omega)
    motor_thrust, motor_cmd, allowed = borrowed(motor_thrust), borrowed(motor_cmd), borrowed(allowed)
    control, integ, prev, desired = borrowed(control), borrowed(integ), borrowed(prev), borrowed(desired)
    mel_memory, prev_modes, controller_type = borrowed(mel_memory), borrowed(prev_modes), borrowed(controller_type)
    values, gidx_pid, gidx_mel = borrowed(values), borrowed(gidx_pid), borrowed(gidx_mel)
    specific_force, acc_sum, gyro_sum = borrowed(specific_force), borrowed(acc_sum), borrowed(gyro_sum)
    last_motor_on, gyro_bias = borrowed(last_motor_on), borrowed(gyro_bias)
    est_rpy_fw, gyro_dps = borrowed(est_rpy_fw), borrowed(gyro_dps)
    position_divider = int(k.position_divider)
    attitude_divider = int(k.attitude_divider)
    for i in range(lo, hi):
        estimate_rpy_deg(est_quat, i, est_rpy_fw)
        held_yaw = setpoint_yaw(i, modes, values_sp)
        mellinger = controller_type[i] == CONTROLLER_MELLINGER
        changed = False
        for m in range(sp.N_MODES):
            if modes[i, m] != prev_modes[i, m]:
                changed = True
                prev_modes[i, m] = modes[i, m]
        if changed:
            reset_pid_state(i, integ, prev)
            for j in range(N_MELLINGER_STATE):
                mel_memory[i, j] = 0.0
            desired[i, DES_YAW] = est_rpy_fw[i, 2]
        for step in range(n_ticks):
            tick = tick0 + step
            for axis in range(3):
                gyro_dps[axis] = math.degrees(omega[i, axis] + gyro_bias[i, axis])
            attitude_tick = tick % attitude_divider == 0
            if mellinger:
                if attitude_tick:
                    mellinger_controller(i, modes, values_sp, est_pos, est_vel, est_quat, est_rpy_fw[i, 2], gyro_dps,
                                         mel_memory, control, values, gidx_mel, k)
            else:
                if attitude_tick:
                    update_desired_yaw(i, modes, values_sp, est_rpy_fw[i, 2], held_yaw, desired, values, gidx_pid, k)
                if tick % position_divider == 0:
                    position_controller(i, modes, values_sp, est_pos, est_vel, est_rpy_fw[i, 2], integ, prev, desired,
                                        values, gidx_pid, k)
                if attitude_tick:
                    attitude_controller(i, modes, values_sp, est_rpy_fw, gyro_dps, integ, prev, desired, control,
                                        values, gidx_pid, k)
                    if control[i, 3] == 0.0:
                        for j in range(4):
                            control[i, j] = 0.0
                        reset_pid_state(i, integ, prev)
                        desired[i, DES_YAW] = est_rpy_fw[i, 2]
            legacy_mixer(i, control, allowed, motor_cmd, k)
            if motor_cmd[i, 0] > 0.0 or motor_cmd[i, 1] > 0.0 or motor_cmd[i, 2] > 0.0 or motor_cmd[i, 3] > 0.0:
                last_motor_on[i] = (tick + 1) * k.dt
            dynamics_step(i, pos, vel, quat, omega, motor_thrust, motor_cmd, specific_force, k)
            for axis in range(3):
                acc_sum[i, axis] += specific_force[i, axis]
                gyro_sum[i, axis] += omega[i, axis]
