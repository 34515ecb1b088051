"""The firmware's 1 kHz stabilizer loop for N drones: controller at its rates, power distribution, physics.

`run_main_loop` advances every drone `n_ticks` main-loop ticks with the setpoint and the state
estimate held fixed (both change at most at 100 Hz, between calls). It is the one compiled hot
path of the simulator: a loop over drones and ticks in machine code, one implementation for any
N. Everything slower (commander, planner, supervisor, estimator) runs in numpy between calls.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from firmware_params.param_file import CONTROLLER_MELLINGER, CONTROLLER_PID
from sim.control_stack.kernel_constants import KernelConstants
from sim.control_stack import setpoint as sp
from sim.jit import inlined_kernel, kernel
from sim.control_stack.controller_mellinger import N_MELLINGER_STATE, mellinger_controller
from sim.control_stack.controller_pid import (
    DES_YAW, N_AXES, attitude_controller, position_controller, reset_pid_state, setpoint_yaw, update_desired_yaw,
)
from sim.control_stack.estimator import WorldEstimate
from sim.dynamics import Bodies, Motors, dynamics_step
from sim.imu import ImuState
from sim.kernel_records import borrowed_record
from sim.params import KernelParams
from sim.control_stack.power_distribution import legacy_mixer


@inlined_kernel
def estimate_rpy_deg(quat: np.ndarray, i: int, out: np.ndarray) -> None:
    """Drone i's roll, pitch, yaw (deg) from quat[i] (xyzw) in the firmware's signs (pitch negated) into out[i]."""
    x, y, z, w = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
    out[i, 0] = math.degrees(math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)))
    out[i, 1] = -math.degrees(math.asin(min(max(2.0 * (w * y - z * x), -1.0), 1.0)))
    out[i, 2] = math.degrees(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


class Controllers(NamedTuple):
    """Each drone's controller (stabilizer.controller: PID or Mellinger) and its state.

    control (N,4) is the output (roll, pitch, yaw int16 commands, thrust); integ and prev
    (N, N_AXES) the PID integrals and previous errors, desired (N,4) the PID's desired attitude
    and thrust, mellinger (N, N_MELLINGER_STATE) the Mellinger memory, prev_modes (N, N_MODES)
    the setpoint modes of the last call (a change resets the controller); gyro_dps (N,3) the body
    rates plus gyro bias the controllers read, deg/s (a row per drone, so two threads running the
    halves of the swarm never share one).
    """

    kind: np.ndarray
    control: np.ndarray
    integ: np.ndarray
    prev: np.ndarray
    desired: np.ndarray
    mellinger: np.ndarray
    prev_modes: np.ndarray
    gyro_dps: np.ndarray


def pid_controllers(n: int) -> Controllers:
    """N PID controllers at rest."""
    return Controllers(
        np.full(n, CONTROLLER_PID, dtype=np.int64), np.zeros((n, 4)), np.zeros((n, N_AXES)), np.zeros((n, N_AXES)),
        np.zeros((n, 4)), np.zeros((n, N_MELLINGER_STATE)), np.zeros((n, sp.N_MODES), dtype=np.int64), np.zeros((n, 3)),
    )


@kernel
def run_main_loop(
    n_ticks: int, tick0: int, setpoints: sp.Setpoints, estimate: WorldEstimate, bodies: Bodies, motors: Motors,
    controllers: Controllers, params: KernelParams, k: KernelConstants, imu: ImuState, lo: int, hi: int,
) -> None:
    """Run drones lo..hi-1 n_ticks main-loop ticks starting at tick number tick0 (array shapes in the records' docstrings).

    The estimate's attitude (estimate.quat (N,4 xyzw)) is converted once per call to the firmware's
    roll/pitch/yaw (into estimate.rpy_fw). Per drone and tick: reset the controller when the
    setpoint's modes changed, run the PID's 100 Hz position loop and 500 Hz attitude loop or the
    500 Hz Mellinger controller (per controllers.kind), mix, and step the body. The rate loop
    reads the body rates plus the IMU's current gyro bias (its white noise is left to the 100 Hz
    readings). imu.acc_sum and imu.gyro_sum accumulate specific force and body rates for the
    estimator's IMU average; motors.last_on records the time a motor last ran (flight detection).
    The records' arrays are borrowed (sim.kernel_records) for the helpers every tick inlines.
    """
    setpoints, estimate, bodies, motors = borrowed_record(setpoints), borrowed_record(estimate), borrowed_record(bodies), borrowed_record(motors)
    controllers, params, imu = borrowed_record(controllers), borrowed_record(params), borrowed_record(imu)
    modes, values_sp = setpoints
    est_pos, est_vel, est_quat, est_rpy_fw = estimate
    controller_type, control, integ, prev, desired, mel_memory, prev_modes, gyro_rows = controllers
    values, gidx_pid, gidx_mel = params.values, params.pid_gains, params.mellinger_gains
    omega, motor_cmd, allowed, last_motor_on = bodies.omega, motors.cmd, motors.allowed, motors.last_on
    acc_sum, gyro_sum, gyro_bias, specific_force = imu.acc_sum, imu.gyro_sum, imu.gyro_bias, bodies.specific_force
    position_divider = int(k.position_divider)
    attitude_divider = int(k.attitude_divider)
    for i in range(lo, hi):
        estimate_rpy_deg(est_quat, i, est_rpy_fw)
        held_yaw = setpoint_yaw(i, modes, values_sp)
        gyro_dps = gyro_rows[i]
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
                    mellinger_controller(i, modes, values_sp, estimate, gyro_dps, mel_memory, control, values, gidx_mel, k)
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
            dynamics_step(i, bodies, motors, k)
            for axis in range(3):
                acc_sum[i, axis] += specific_force[i, axis]
                gyro_sum[i, axis] += omega[i, axis]
