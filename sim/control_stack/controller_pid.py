"""The firmware's cascaded PID controller (controller_pid.c, position_controller_pid.c,
attitude_pid_controller.c) over drones: position/velocity at 100 Hz, attitude and rate at 500 Hz.

Gains are read from the param store's value matrix on every tick, so a param write applies at
once. Outputs are the legacy control: roll/pitch/yaw as int16 actuator commands and thrust in
motor command units. As in the firmware, the PID cascade uses no velocity or acceleration feed
forward from a full-state setpoint (the x/y/z velocity PIDs' kFF act on the velocity setpoint
the position PIDs produce, 0 by default); the Mellinger controller does use them.
"""

from __future__ import annotations

import math

import numpy as np

from sim.control_stack.kernel_constants import KernelConstants
from sim.control_stack import setpoint as sp
from sim.jit import inlined_kernel
from sim.control_stack.pid import pid_update

# PID axes: columns of the integrator and previous-error arrays (N, 12).
AXIS_X, AXIS_Y, AXIS_Z, AXIS_VX, AXIS_VY, AXIS_VZ = 0, 1, 2, 3, 4, 5
AXIS_ROLL, AXIS_PITCH, AXIS_YAW, AXIS_ROLL_RATE, AXIS_PITCH_RATE, AXIS_YAW_RATE = 6, 7, 8, 9, 10, 11
N_AXES = 12

# Gain slots: for axis a, kp/ki/kd/kff are slots 4a..4a+3; then the limits.
_AXIS_PARAMS = (
    ("posCtlPid", ("xKp", "xKi", "xKd", "xKff")),
    ("posCtlPid", ("yKp", "yKi", "yKd", "yKff")),
    ("posCtlPid", ("zKp", "zKi", "zKd", "zKff")),
    ("velCtlPid", ("vxKp", "vxKi", "vxKd", "vxKFF")),
    ("velCtlPid", ("vyKp", "vyKi", "vyKd", "vyKFF")),
    ("velCtlPid", ("vzKp", "vzKi", "vzKd", "vzKFF")),
    ("pid_attitude", ("roll_kp", "roll_ki", "roll_kd", "roll_kff")),
    ("pid_attitude", ("pitch_kp", "pitch_ki", "pitch_kd", "pitch_kff")),
    ("pid_attitude", ("yaw_kp", "yaw_ki", "yaw_kd", "yaw_kff")),
    ("pid_rate", ("roll_kp", "roll_ki", "roll_kd", "roll_kff")),
    ("pid_rate", ("pitch_kp", "pitch_ki", "pitch_kd", "pitch_kff")),
    ("pid_rate", ("yaw_kp", "yaw_ki", "yaw_kd", "yaw_kff")),
)
G_THRUST_BASE, G_THRUST_MIN, G_R_LIMIT, G_P_LIMIT = 48, 49, 50, 51
G_X_VEL_MAX, G_Y_VEL_MAX, G_Z_VEL_MAX, G_YAW_MAX_DELTA = 52, 53, 54, 55
PID_GAIN_PARAMS = tuple(f"{group}.{name}" for group, names in _AXIS_PARAMS for name in names) + (
    "posCtlPid.thrustBase",
    "posCtlPid.thrustMin",
    "posCtlPid.rLimit",
    "posCtlPid.pLimit",
    "posCtlPid.xVelMax",
    "posCtlPid.yVelMax",
    "posCtlPid.zVelMax",
    "pid_attitude.yawMaxDelta",
)

# Controller memory (N, 4): desired roll, pitch, yaw (deg) and the position loop's thrust.
DES_ROLL, DES_PITCH, DES_YAW, DES_THRUST = 0, 1, 2, 3


@inlined_kernel
def _run_axis(i, axis, error, desired, integ, prev, values, gidx, dt, i_limit, output_limit):
    """One PID axis of drone i with gains taken from the param values (N, P) through gidx."""
    base = 4 * axis
    return pid_update(
        i, axis, error, desired, integ, prev,
        (values[i, gidx[base]], values[i, gidx[base + 1]], values[i, gidx[base + 2]], values[i, gidx[base + 3]]),
        dt, i_limit, output_limit,
    )


@inlined_kernel
def reset_pid_state(i: int, integ: np.ndarray, prev: np.ndarray) -> None:
    """Zero drone i's integrators and previous errors (pidReset of every axis)."""
    for axis in range(integ.shape[1]):
        integ[i, axis] = 0.0
        prev[i, axis] = 0.0


@inlined_kernel
def _wrap_degrees(angle):
    """capAngle: an angle in degrees wrapped to [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


@inlined_kernel
def position_controller(
    i: int, modes: np.ndarray, values_sp: np.ndarray, est_pos: np.ndarray, est_vel: np.ndarray, est_yaw_deg: float,
    integ: np.ndarray, prev: np.ndarray, desired: np.ndarray, values: np.ndarray, gidx: np.ndarray, k: KernelConstants,
) -> None:
    """positionController + velocityController of drone i at 100 Hz: desired roll/pitch (deg) and thrust in `desired`.

    Position PIDs work in body-yaw-aligned axes and give a velocity limited to velMax * 1.1; velocity
    PIDs give pitch = -PID(vx), roll = -PID(vy) limited to rLimit/pLimit, and thrust = PID(vz) * 1000
    + thrustBase, floored at thrustMin.
    """
    dt = k.dt * k.position_divider
    yaw = math.radians(est_yaw_deg)
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    i_limit = k.pos_ilimit
    x_limit = values[i, gidx[G_X_VEL_MAX]] * k.vel_overhead
    y_limit = values[i, gidx[G_Y_VEL_MAX]] * k.vel_overhead
    z_limit = max(values[i, gidx[G_Z_VEL_MAX]], k.min_z_vel_limit) * k.vel_overhead
    px, py = values_sp[i, sp.POS_X], values_sp[i, sp.POS_Y]
    setp_body_x = px * cos_yaw + py * sin_yaw
    setp_body_y = -px * sin_yaw + py * cos_yaw
    state_body_x = est_pos[i, 0] * cos_yaw + est_pos[i, 1] * sin_yaw
    state_body_y = -est_pos[i, 0] * sin_yaw + est_pos[i, 1] * cos_yaw
    vx_sp, vy_sp, vz_sp = values_sp[i, sp.VEL_X], values_sp[i, sp.VEL_Y], values_sp[i, sp.VEL_Z]
    world_vx, world_vy = vx_sp, vy_sp
    body = values_sp[i, sp.VELOCITY_BODY] != 0.0
    if modes[i, sp.MODE_X] == sp.ABS:
        vx_sp = _run_axis(i, AXIS_X, setp_body_x - state_body_x, setp_body_x, integ, prev, values, gidx, dt, i_limit, x_limit)
    elif not body:
        vx_sp = world_vx * cos_yaw + world_vy * sin_yaw
    if modes[i, sp.MODE_Y] == sp.ABS:
        vy_sp = _run_axis(i, AXIS_Y, setp_body_y - state_body_y, setp_body_y, integ, prev, values, gidx, dt, i_limit, y_limit)
    elif not body:
        vy_sp = world_vy * cos_yaw - world_vx * sin_yaw
    if modes[i, sp.MODE_Z] == sp.ABS:
        pz = values_sp[i, sp.POS_Z]
        vz_sp = _run_axis(i, AXIS_Z, pz - est_pos[i, 2], pz, integ, prev, values, gidx, dt, i_limit, z_limit)

    r_limit = values[i, gidx[G_R_LIMIT]]
    p_limit = values[i, gidx[G_P_LIMIT]]
    state_body_vx = est_vel[i, 0] * cos_yaw + est_vel[i, 1] * sin_yaw
    state_body_vy = -est_vel[i, 0] * sin_yaw + est_vel[i, 1] * cos_yaw
    pitch = -_run_axis(i, AXIS_VX, vx_sp - state_body_vx, vx_sp, integ, prev, values, gidx, dt, i_limit, p_limit * k.rp_overhead)
    roll = -_run_axis(i, AXIS_VY, vy_sp - state_body_vy, vy_sp, integ, prev, values, gidx, dt, i_limit, r_limit * k.rp_overhead)
    desired[i, DES_ROLL] = min(max(roll, -r_limit), r_limit)
    desired[i, DES_PITCH] = min(max(pitch, -p_limit), p_limit)
    vz_limit = k.cmd_max / 2.0 / k.thrust_scale
    thrust_raw = _run_axis(i, AXIS_VZ, vz_sp - est_vel[i, 2], vz_sp, integ, prev, values, gidx, dt, i_limit, vz_limit)
    thrust = thrust_raw * k.thrust_scale + values[i, gidx[G_THRUST_BASE]]
    thrust = max(thrust, values[i, gidx[G_THRUST_MIN]])
    desired[i, DES_THRUST] = min(max(thrust, 0.0), k.cmd_max)


@inlined_kernel
def setpoint_yaw(i: int, modes: np.ndarray, values_sp: np.ndarray) -> float:
    """The yaw (deg, wrapped) drone i's setpoint holds in abs yaw or quat mode, constant while the setpoint is; else 0."""
    if modes[i, sp.MODE_YAW] == sp.ABS:
        return _wrap_degrees(values_sp[i, sp.ATT_YAW])
    if modes[i, sp.MODE_QUAT] == sp.ABS:
        qx, qy, qz, qw = values_sp[i, sp.QUAT_X], values_sp[i, sp.QUAT_Y], values_sp[i, sp.QUAT_Z], values_sp[i, sp.QUAT_W]
        return _wrap_degrees(math.degrees(math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))))
    return 0.0


@inlined_kernel
def update_desired_yaw(
    i: int, modes: np.ndarray, values_sp: np.ndarray, est_yaw_fw: float, held_yaw: float, desired: np.ndarray,
    values: np.ndarray, gidx: np.ndarray, k: KernelConstants,
) -> None:
    """Drone i's 500 Hz yaw bookkeeping: velocity mode integrates the yaw rate, abs and quat take held_yaw (setpoint_yaw).

    A nonzero pid_attitude.yawMaxDelta keeps the integrated yaw within that many degrees of the estimate.
    """
    if modes[i, sp.MODE_YAW] == sp.VELOCITY:
        dt = k.dt * k.attitude_divider
        yaw = _wrap_degrees(desired[i, DES_YAW] + values_sp[i, sp.RATE_YAW] * dt)
        max_delta = values[i, gidx[G_YAW_MAX_DELTA]]
        if max_delta != 0.0:
            delta = _wrap_degrees(yaw - est_yaw_fw)
            if delta > max_delta:
                yaw = est_yaw_fw + max_delta
            elif delta < -max_delta:
                yaw = est_yaw_fw - max_delta
        desired[i, DES_YAW] = _wrap_degrees(yaw)
    elif modes[i, sp.MODE_YAW] == sp.ABS or modes[i, sp.MODE_QUAT] == sp.ABS:
        desired[i, DES_YAW] = held_yaw
    else:
        desired[i, DES_YAW] = _wrap_degrees(desired[i, DES_YAW])


@inlined_kernel
def attitude_controller(
    i: int, modes: np.ndarray, values_sp: np.ndarray, est_rpy_fw: np.ndarray, gyro_dps: np.ndarray, integ: np.ndarray,
    prev: np.ndarray, desired: np.ndarray, control: np.ndarray, values: np.ndarray, gidx: np.ndarray, k: KernelConstants,
) -> None:
    """The 500 Hz half of controllerPid for drone i: attitude PID (deg -> deg/s), rate PID (deg/s -> int16).

    est_rpy_fw (N,3) is the estimate in the firmware's signs (pitch negated); gyro_dps (3,) drone i's
    body rates in math signs, fed as (x, -y, z) like the firmware. control (N,4) receives roll,
    pitch, yaw (int16 commands, yaw negated) and thrust.
    """
    dt = k.dt * k.attitude_divider
    if modes[i, sp.MODE_Z] == sp.DISABLE:
        thrust = values_sp[i, sp.THRUST]
    else:
        thrust = desired[i, DES_THRUST]
    if modes[i, sp.MODE_X] == sp.DISABLE or modes[i, sp.MODE_Y] == sp.DISABLE:
        desired[i, DES_ROLL] = values_sp[i, sp.ATT_ROLL]
        desired[i, DES_PITCH] = values_sp[i, sp.ATT_PITCH]
    roll_des, pitch_des, yaw_des = desired[i, DES_ROLL], desired[i, DES_PITCH], desired[i, DES_YAW]
    roll_rate = _run_axis(i, AXIS_ROLL, roll_des - est_rpy_fw[i, 0], roll_des, integ, prev, values, gidx, dt, k.roll_ilimit, 0.0)
    pitch_rate = _run_axis(i, AXIS_PITCH, pitch_des - est_rpy_fw[i, 1], pitch_des, integ, prev, values, gidx, dt, k.pitch_ilimit, 0.0)
    yaw_error = yaw_des - est_rpy_fw[i, 2]
    if yaw_error > 180.0:
        yaw_error -= 360.0
    elif yaw_error < -180.0:
        yaw_error += 360.0
    yaw_rate = _run_axis(i, AXIS_YAW, yaw_error, yaw_des, integ, prev, values, gidx, dt, k.yaw_ilimit, 0.0)
    if modes[i, sp.MODE_ROLL] == sp.VELOCITY:
        roll_rate = values_sp[i, sp.RATE_ROLL]
        integ[i, AXIS_ROLL] = 0.0
        prev[i, AXIS_ROLL] = 0.0
    if modes[i, sp.MODE_PITCH] == sp.VELOCITY:
        pitch_rate = values_sp[i, sp.RATE_PITCH]
        integ[i, AXIS_PITCH] = 0.0
        prev[i, AXIS_PITCH] = 0.0
    limit = k.int16_limit
    roll_out = _run_axis(i, AXIS_ROLL_RATE, roll_rate - gyro_dps[0], roll_rate, integ, prev, values, gidx, dt, k.rollrate_ilimit, 0.0)
    pitch_out = _run_axis(i, AXIS_PITCH_RATE, pitch_rate + gyro_dps[1], pitch_rate, integ, prev, values, gidx, dt, k.pitchrate_ilimit, 0.0)
    yaw_out = _run_axis(i, AXIS_YAW_RATE, yaw_rate - gyro_dps[2], yaw_rate, integ, prev, values, gidx, dt, k.yawrate_ilimit, 0.0)
    control[i, 0] = min(max(roll_out, -limit - 1.0), limit)
    control[i, 1] = min(max(pitch_out, -limit - 1.0), limit)
    control[i, 2] = -min(max(yaw_out, -limit - 1.0), limit)
    control[i, 3] = thrust
