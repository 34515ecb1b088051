"""The firmware's 1 kHz stabilizer loop for N drones: controller at its rates, power distribution, physics.

`run_main_loop` advances every drone `n_ticks` main-loop ticks with the setpoint and the state
estimate held fixed (both change at most at 100 Hz, between calls). It is the one compiled hot
path of the simulator; everything slower (commander, planner, supervisor, estimator) runs in
numpy between calls.
"""

from __future__ import annotations

import numpy as np

from sim import kernel_constants as kc
from sim import setpoint as sp
from sim.compiled import kernel
from sim.controller_mellinger import mellinger_controller
from sim.controller_pid import DES_YAW, attitude_controller, position_controller, reset_pid_state, update_desired_yaw
from sim.dynamics import dynamics_step
from sim.power_distribution import legacy_mixer

CONTROLLER_PID = 1
CONTROLLER_MELLINGER = 2


@kernel
def run_main_loop(
    n_ticks, tick0, modes, values_sp, est_pos, est_vel, est_quat, est_rpy_fw,
    pos, vel, quat, omega, motor_thrust, motor_cmd, allowed,
    control, control_pid, control_mel, integ, prev, desired, mel_memory, prev_modes, controller_type,
    values, gidx_pid, gidx_mel, k, specific_force, acc_sum, gyro_sum,
):
    """Run n_ticks main-loop ticks starting at tick number tick0 (shapes in the module docstrings).

    Per tick: reset the controllers of drones whose setpoint modes changed, run the PID's 100 Hz
    position loop and 500 Hz attitude loop or the 500 Hz Mellinger controller (per controller_type),
    mix, and step the bodies. The rate loop reads the body rates directly (a noise-free gyro).
    acc_sum and gyro_sum (N,3) accumulate the specific force and body rates for the estimator.
    """
    n = modes.shape[0]
    position_divider = int(k[kc.POSITION_DIVIDER])
    attitude_divider = int(k[kc.ATTITUDE_DIVIDER])
    mellinger = controller_type == CONTROLLER_MELLINGER
    any_mellinger = np.any(mellinger)
    any_pid = not np.all(mellinger)
    mel_rows = np.where(mellinger, 1.0, 0.0).reshape(n, 1)
    for step in range(n_ticks):
        tick = tick0 + step
        changed = np.zeros(n, dtype=np.bool_)
        for m in range(sp.N_MODES):
            changed |= modes[:, m] != prev_modes[:, m]
        if np.any(changed):
            reset_pid_state(changed, integ, prev)
            mel_memory[:, :] = mel_memory * np.where(changed, 0.0, 1.0).reshape(n, 1)
            desired[:, DES_YAW] = np.where(changed, est_rpy_fw[:, 2], desired[:, DES_YAW])
            prev_modes[:, :] = modes
        gyro_dps = np.degrees(omega)
        attitude_tick = tick % attitude_divider == 0
        if any_pid:
            if attitude_tick:
                update_desired_yaw(modes, values_sp, est_rpy_fw[:, 2], desired, values, gidx_pid, k)
            if tick % position_divider == 0:
                position_controller(modes, values_sp, est_pos, est_vel, est_rpy_fw[:, 2], integ, prev, desired, values, gidx_pid, k)
            if attitude_tick:
                attitude_controller(modes, values_sp, est_rpy_fw, gyro_dps, integ, prev, desired, control_pid, values, gidx_pid, k)
                off = control_pid[:, 3] == 0.0
                if np.any(off):
                    control_pid[:, :] = control_pid * np.where(off, 0.0, 1.0).reshape(n, 1)
                    reset_pid_state(off, integ, prev)
                    desired[:, DES_YAW] = np.where(off, est_rpy_fw[:, 2], desired[:, DES_YAW])
        if any_mellinger and attitude_tick:
            mellinger_controller(modes, values_sp, est_pos, est_vel, est_quat, est_rpy_fw[:, 2], gyro_dps, mel_memory,
                                 control_mel, values, gidx_mel, k)
        control[:, :] = control_mel * mel_rows + control_pid * (1.0 - mel_rows)
        legacy_mixer(control, allowed, motor_cmd, k)
        dynamics_step(pos, vel, quat, omega, motor_thrust, motor_cmd, specific_force, k)
        acc_sum += specific_force
        gyro_sum += omega
