"""The firmware's cascaded PID controller (controller_pid.c, position_controller_pid.c,
attitude_pid_controller.c) over drones: position/velocity at 100 Hz, attitude and rate at 500 Hz.

Gains are read from the param store's value matrix on every tick, so a param write applies at
once. Outputs are the legacy control: roll/pitch/yaw as int16 actuator commands and thrust in
motor command units. As in the firmware, the PID cascade uses no velocity or acceleration feed
forward from a full-state setpoint (the x/y/z velocity PIDs' kFF act on the velocity setpoint
the position PIDs produce, 0 by default); the Mellinger controller does use them.
"""

from __future__ import annotations

import numpy as np

from sim import kernel_constants as kc
from sim import setpoint as sp
from sim.compiled import kernel
from sim.pid import pid_from_error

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


@kernel
def _run_axis(axis, desired, measured, integ, prev, values, gidx, dt, i_limit, output_limit):
    """One PID axis over drones with gains taken from the param values (N, P) through gidx."""
    base = 4 * axis
    return pid_from_error(
        desired - measured, desired, integ[:, axis], prev[:, axis],
        values[:, gidx[base]], values[:, gidx[base + 1]], values[:, gidx[base + 2]], values[:, gidx[base + 3]],
        dt, i_limit, output_limit,
    )


@kernel
def reset_pid_state(mask, integ, prev):
    """Zero the integrators and previous errors (N, 12) of the drones in mask (N,) bool (pidReset)."""
    keep = (1.0 - mask.astype(np.float64)).reshape(mask.shape[0], 1)
    integ[:, :] = integ * keep
    prev[:, :] = prev * keep


@kernel
def position_controller(modes, values_sp, est_pos, est_vel, est_yaw_deg, integ, prev, desired, values, gidx, k):
    """positionController + velocityController at 100 Hz: sets desired roll/pitch (deg) and thrust in `desired`.

    Position PIDs work in body-yaw-aligned axes and give a velocity limited to velMax * 1.1; velocity
    PIDs give pitch = -PID(vx), roll = -PID(vy) limited to rLimit/pLimit, and thrust = PID(vz) * 1000
    + thrustBase, floored at thrustMin.
    """
    n = modes.shape[0]
    dt = k[kc.DT] * k[kc.POSITION_DIVIDER]
    cos_yaw = np.cos(np.radians(est_yaw_deg))
    sin_yaw = np.sin(np.radians(est_yaw_deg))
    ones = np.ones(n)
    x_limit = values[:, gidx[G_X_VEL_MAX]] * k[kc.VEL_OVERHEAD]
    y_limit = values[:, gidx[G_Y_VEL_MAX]] * k[kc.VEL_OVERHEAD]
    z_limit = np.maximum(values[:, gidx[G_Z_VEL_MAX]], k[kc.MIN_Z_VEL_LIMIT]) * k[kc.VEL_OVERHEAD]
    setp_body_x = values_sp[:, sp.POS_X] * cos_yaw + values_sp[:, sp.POS_Y] * sin_yaw
    setp_body_y = -values_sp[:, sp.POS_X] * sin_yaw + values_sp[:, sp.POS_Y] * cos_yaw
    state_body_x = est_pos[:, 0] * cos_yaw + est_pos[:, 1] * sin_yaw
    state_body_y = -est_pos[:, 0] * sin_yaw + est_pos[:, 1] * cos_yaw
    gvx, gvy = values_sp[:, sp.VEL_X], values_sp[:, sp.VEL_Y]
    world = values_sp[:, sp.VELOCITY_BODY] == 0.0
    vx_sp = np.where(world, gvx * cos_yaw + gvy * sin_yaw, gvx)
    vy_sp = np.where(world, gvy * cos_yaw - gvx * sin_yaw, gvy)
    vz_sp = values_sp[:, sp.VEL_Z].copy()
    i_limit = k[kc.POS_ILIMIT]
    out_x = _run_axis(AXIS_X, setp_body_x, state_body_x, integ, prev, values, gidx, dt, i_limit, x_limit)
    out_y = _run_axis(AXIS_Y, setp_body_y, state_body_y, integ, prev, values, gidx, dt, i_limit, y_limit)
    out_z = _run_axis(AXIS_Z, values_sp[:, sp.POS_Z], est_pos[:, 2], integ, prev, values, gidx, dt, i_limit, z_limit)
    vx_sp = np.where(modes[:, sp.MODE_X] == sp.ABS, out_x, vx_sp)
    vy_sp = np.where(modes[:, sp.MODE_Y] == sp.ABS, out_y, vy_sp)
    vz_sp = np.where(modes[:, sp.MODE_Z] == sp.ABS, out_z, vz_sp)

    r_limit = values[:, gidx[G_R_LIMIT]]
    p_limit = values[:, gidx[G_P_LIMIT]]
    state_body_vx = est_vel[:, 0] * cos_yaw + est_vel[:, 1] * sin_yaw
    state_body_vy = -est_vel[:, 0] * sin_yaw + est_vel[:, 1] * cos_yaw
    pitch = -_run_axis(AXIS_VX, vx_sp, state_body_vx, integ, prev, values, gidx, dt, i_limit, p_limit * k[kc.RP_OVERHEAD])
    roll = -_run_axis(AXIS_VY, vy_sp, state_body_vy, integ, prev, values, gidx, dt, i_limit, r_limit * k[kc.RP_OVERHEAD])
    desired[:, DES_ROLL] = np.minimum(np.maximum(roll, -r_limit), r_limit)
    desired[:, DES_PITCH] = np.minimum(np.maximum(pitch, -p_limit), p_limit)
    vz_limit = ones * (k[kc.CMD_MAX] / 2.0 / k[kc.THRUST_SCALE])
    thrust_raw = _run_axis(AXIS_VZ, vz_sp, est_vel[:, 2], integ, prev, values, gidx, dt, i_limit, vz_limit)
    thrust = thrust_raw * k[kc.THRUST_SCALE] + values[:, gidx[G_THRUST_BASE]]
    thrust = np.maximum(thrust, values[:, gidx[G_THRUST_MIN]])
    desired[:, DES_THRUST] = np.minimum(np.maximum(thrust, 0.0), k[kc.CMD_MAX])


@kernel
def update_desired_yaw(modes, values_sp, est_yaw_fw, desired, values, gidx, k):
    """The 500 Hz yaw bookkeeping: velocity mode integrates the yaw rate, abs copies the yaw, quat takes its yaw.

    A nonzero pid_attitude.yawMaxDelta keeps the integrated yaw within that many degrees of the estimate.
    """
    dt = k[kc.DT] * k[kc.ATTITUDE_DIVIDER]
    integrated = (desired[:, DES_YAW] + values_sp[:, sp.RATE_YAW] * dt + 180.0) % 360.0 - 180.0
    max_delta = values[:, gidx[G_YAW_MAX_DELTA]]
    delta = (integrated - est_yaw_fw + 180.0) % 360.0 - 180.0
    capped = np.where(delta > max_delta, est_yaw_fw + max_delta, np.where(delta < -max_delta, est_yaw_fw - max_delta, integrated))
    integrated = np.where(max_delta != 0.0, capped, integrated)
    q = values_sp[:, sp.QUAT]
    quat_yaw = np.degrees(np.arctan2(2.0 * (q[:, 3] * q[:, 2] + q[:, 0] * q[:, 1]), 1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2)))
    yaw = np.where(
        modes[:, sp.MODE_YAW] == sp.VELOCITY,
        integrated,
        np.where(modes[:, sp.MODE_YAW] == sp.ABS, values_sp[:, sp.ATT_YAW],
                 np.where(modes[:, sp.MODE_QUAT] == sp.ABS, quat_yaw, desired[:, DES_YAW])),
    )
    desired[:, DES_YAW] = (yaw + 180.0) % 360.0 - 180.0


@kernel
def attitude_controller(modes, values_sp, est_rpy_fw, gyro_dps, integ, prev, desired, control, values, gidx, k):
    """The 500 Hz half of controllerPid: attitude PID (deg -> deg/s), rate PID (deg/s -> int16), legacy outputs.

    est_rpy_fw (N,3) is the estimate in the firmware's signs (pitch negated); gyro_dps (N,3) the body
    rates in math signs, fed as (x, -y, z) like the firmware. control (N,4) receives roll, pitch,
    yaw (int16 commands, yaw negated) and thrust.
    """
    dt = k[kc.DT] * k[kc.ATTITUDE_DIVIDER]
    n = modes.shape[0]
    no_limit = np.zeros(n)
    thrust = np.where(modes[:, sp.MODE_Z] == sp.DISABLE, values_sp[:, sp.THRUST], desired[:, DES_THRUST])
    manual_rp = (modes[:, sp.MODE_X] == sp.DISABLE) | (modes[:, sp.MODE_Y] == sp.DISABLE)
    roll_des = np.where(manual_rp, values_sp[:, sp.ATT_ROLL], desired[:, DES_ROLL])
    pitch_des = np.where(manual_rp, values_sp[:, sp.ATT_PITCH], desired[:, DES_PITCH])
    desired[:, DES_ROLL] = roll_des
    desired[:, DES_PITCH] = pitch_des
    base = 4 * AXIS_ROLL
    roll_rate = pid_from_error(
        roll_des - est_rpy_fw[:, 0], roll_des, integ[:, AXIS_ROLL], prev[:, AXIS_ROLL],
        values[:, gidx[base]], values[:, gidx[base + 1]], values[:, gidx[base + 2]], values[:, gidx[base + 3]],
        dt, k[kc.ROLL_ILIMIT], no_limit)
    base = 4 * AXIS_PITCH
    pitch_rate = pid_from_error(
        pitch_des - est_rpy_fw[:, 1], pitch_des, integ[:, AXIS_PITCH], prev[:, AXIS_PITCH],
        values[:, gidx[base]], values[:, gidx[base + 1]], values[:, gidx[base + 2]], values[:, gidx[base + 3]],
        dt, k[kc.PITCH_ILIMIT], no_limit)
    yaw_error = desired[:, DES_YAW] - est_rpy_fw[:, 2]
    yaw_error = np.where(yaw_error > 180.0, yaw_error - 360.0, np.where(yaw_error < -180.0, yaw_error + 360.0, yaw_error))
    base = 4 * AXIS_YAW
    yaw_rate = pid_from_error(
        yaw_error, desired[:, DES_YAW], integ[:, AXIS_YAW], prev[:, AXIS_YAW],
        values[:, gidx[base]], values[:, gidx[base + 1]], values[:, gidx[base + 2]], values[:, gidx[base + 3]],
        dt, k[kc.YAW_ILIMIT], no_limit)
    roll_velocity = modes[:, sp.MODE_ROLL] == sp.VELOCITY
    pitch_velocity = modes[:, sp.MODE_PITCH] == sp.VELOCITY
    roll_rate = np.where(roll_velocity, values_sp[:, sp.RATE_ROLL], roll_rate)
    pitch_rate = np.where(pitch_velocity, values_sp[:, sp.RATE_PITCH], pitch_rate)
    integ[:, AXIS_ROLL] = np.where(roll_velocity, 0.0, integ[:, AXIS_ROLL])
    prev[:, AXIS_ROLL] = np.where(roll_velocity, 0.0, prev[:, AXIS_ROLL])
    integ[:, AXIS_PITCH] = np.where(pitch_velocity, 0.0, integ[:, AXIS_PITCH])
    prev[:, AXIS_PITCH] = np.where(pitch_velocity, 0.0, prev[:, AXIS_PITCH])

    limit = k[kc.INT16_LIMIT]
    control[:, 0] = _rate_axis(AXIS_ROLL_RATE, roll_rate, gyro_dps[:, 0], integ, prev, values, gidx, dt, k[kc.ROLLRATE_ILIMIT], no_limit, limit)
    control[:, 1] = _rate_axis(AXIS_PITCH_RATE, pitch_rate, -gyro_dps[:, 1], integ, prev, values, gidx, dt, k[kc.PITCHRATE_ILIMIT], no_limit, limit)
    control[:, 2] = -_rate_axis(AXIS_YAW_RATE, yaw_rate, gyro_dps[:, 2], integ, prev, values, gidx, dt, k[kc.YAWRATE_ILIMIT], no_limit, limit)
    control[:, 3] = thrust


@kernel
def _rate_axis(axis, target, rate, integ, prev, values, gidx, dt, i_limit, no_limit, limit):
    """One rate PID axis (deg/s in, actuator command out), saturated to int16 like saturateSignedInt16."""
    out = _run_axis(axis, target, rate, integ, prev, values, gidx, dt, i_limit, no_limit)
    return np.minimum(np.maximum(out, -limit - 1.0), limit)
