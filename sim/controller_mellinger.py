"""The firmware's Mellinger controller (controller_mellinger.c) over drones, run at 500 Hz.

Geometric tracking on SO(3): a desired thrust vector from position, velocity and integral errors
plus the setpoint's acceleration feed forward, a desired attitude from it and the yaw, and
moments from the rotation error, the rate error (against the setpoint's rate feed forward) and
its derivative. Gains come from the ctrlMel params; the mass is the firmware's CF_MASS, which
does not count decks, and the integrators absorb the difference as on a real drone.
"""

from __future__ import annotations

import numpy as np

from sim import kernel_constants as kc
from sim import setpoint as sp
from sim.attitude import rotation_matrices
from sim.compiled import kernel

MELLINGER_PARAMS = tuple(
    f"ctrlMel.{name}"
    for name in (
        "mass", "massThrust", "kp_xy", "kd_xy", "ki_xy", "i_range_xy", "kp_z", "kd_z", "ki_z", "i_range_z",
        "kR_xy", "kw_xy", "ki_m_xy", "i_range_m_xy", "kR_z", "kw_z", "ki_m_z", "i_range_m_z", "kd_omega_rp",
    )
)
(M_MASS, M_MASS_THRUST, M_KP_XY, M_KD_XY, M_KI_XY, M_IR_XY, M_KP_Z, M_KD_Z, M_KI_Z, M_IR_Z,
 M_KR_XY, M_KW_XY, M_KI_M_XY, M_IR_M_XY, M_KR_Z, M_KW_Z, M_KI_M_Z, M_IR_M_Z, M_KD_OMEGA) = range(19)

# Mellinger memory (N, 8): position integral x, y, z; moment integral x, y, z; previous rate error x, y.
N_MELLINGER_STATE = 8


@kernel
def _clamp(x, limit):
    return np.minimum(np.maximum(x, -limit), limit)


@kernel
def mellinger_controller(modes, values_sp, est_pos, est_vel, est_quat, est_yaw_deg, gyro_dps, memory, control, values, gidx, k):
    """One 500 Hz Mellinger update of the drones (all rows); writes control (N,4) roll, pitch, yaw, thrust."""
    dt = k[kc.DT] * k[kc.ATTITUDE_DIVIDER]
    n = modes.shape[0]
    abs_pos = np.empty((n, 3))
    for axis in range(3):
        abs_pos[:, axis] = np.where(modes[:, axis] == sp.ABS, 1.0, 0.0)
    r_error = (values_sp[:, sp.POS] - est_pos) * abs_pos
    v_error = values_sp[:, sp.VEL] - est_vel
    memory[:, 0] = _clamp(memory[:, 0] + r_error[:, 0] * dt, values[:, gidx[M_IR_XY]])
    memory[:, 1] = _clamp(memory[:, 1] + r_error[:, 1] * dt, values[:, gidx[M_IR_XY]])
    memory[:, 2] = _clamp(memory[:, 2] + r_error[:, 2] * dt, values[:, gidx[M_IR_Z]])
    mass = values[:, gidx[M_MASS]]
    target = np.empty((n, 3))
    target[:, 0] = mass * values_sp[:, sp.ACC_X] + values[:, gidx[M_KP_XY]] * r_error[:, 0] + values[:, gidx[M_KD_XY]] * v_error[:, 0] + values[:, gidx[M_KI_XY]] * memory[:, 0]
    target[:, 1] = mass * values_sp[:, sp.ACC_Y] + values[:, gidx[M_KP_XY]] * r_error[:, 1] + values[:, gidx[M_KD_XY]] * v_error[:, 1] + values[:, gidx[M_KI_XY]] * memory[:, 1]
    target[:, 2] = (mass * (values_sp[:, sp.ACC_Z] + k[kc.GRAVITY]) + values[:, gidx[M_KP_Z]] * r_error[:, 2] + values[:, gidx[M_KD_Z]] * v_error[:, 2]
                    + values[:, gidx[M_KI_Z]] * memory[:, 2])

    q = values_sp[:, sp.QUAT]
    quat_yaw = np.arctan2(2.0 * (q[:, 3] * q[:, 2] + q[:, 0] * q[:, 1]), 1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2))
    yaw = np.where(
        modes[:, sp.MODE_YAW] == sp.VELOCITY,
        np.radians(est_yaw_deg + values_sp[:, sp.RATE_YAW] * dt),
        np.where(modes[:, sp.MODE_YAW] == sp.ABS, np.radians(values_sp[:, sp.ATT_YAW]),
                 np.where(modes[:, sp.MODE_QUAT] == sp.ABS, quat_yaw, np.radians(est_yaw_deg))),
    )
    rot = rotation_matrices(est_quat)
    current_thrust = target[:, 0] * rot[:, 0, 2] + target[:, 1] * rot[:, 1, 2] + target[:, 2] * rot[:, 2, 2]
    norm = np.sqrt(target[:, 0] ** 2 + target[:, 1] ** 2 + target[:, 2] ** 2) + 1e-12
    zx, zy, zz = target[:, 0] / norm, target[:, 1] / norm, target[:, 2] / norm
    cx, cy = np.cos(yaw), np.sin(yaw)
    yx, yy, yz = -zz * cy, zz * cx, zx * cy - zy * cx  # z_des x (cos yaw, sin yaw, 0)
    ynorm = np.sqrt(yx * yx + yy * yy + yz * yz) + 1e-12
    yx, yy, yz = yx / ynorm, yy / ynorm, yz / ynorm
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
    des = np.empty((n, 3, 3))
    des[:, 0, 0], des[:, 1, 0], des[:, 2, 0] = xx, xy, xz
    des[:, 0, 1], des[:, 1, 1], des[:, 2, 1] = yx, yy, yz
    des[:, 0, 2], des[:, 1, 2], des[:, 2, 2] = zx, zy, zz
    # e_R = 1/2 vee(R_des^T R - R^T R_des)
    m = np.zeros((n, 3, 3))
    for a in range(3):
        for b in range(3):
            for c in range(3):
                m[:, a, b] += des[:, c, a] * rot[:, c, b] - rot[:, c, a] * des[:, c, b]
    e_rx, e_ry, e_rz = 0.5 * m[:, 2, 1], 0.5 * m[:, 0, 2], 0.5 * m[:, 1, 0]

    omega = np.radians(gyro_dps)
    ew_x = np.radians(values_sp[:, sp.RATE_ROLL]) - omega[:, 0]
    ew_y = -np.radians(values_sp[:, sp.RATE_PITCH]) - omega[:, 1]
    ew_z = np.radians(values_sp[:, sp.RATE_YAW]) - omega[:, 2]
    d_x = (ew_x - memory[:, 6]) / dt
    d_y = (ew_y - memory[:, 7]) / dt
    memory[:, 6], memory[:, 7] = ew_x, ew_y
    memory[:, 3] = _clamp(memory[:, 3] - e_rx * dt, values[:, gidx[M_IR_M_XY]])
    memory[:, 4] = _clamp(memory[:, 4] - e_ry * dt, values[:, gidx[M_IR_M_XY]])
    memory[:, 5] = _clamp(memory[:, 5] - e_rz * dt, values[:, gidx[M_IR_M_Z]])
    moment_x = -values[:, gidx[M_KR_XY]] * e_rx + values[:, gidx[M_KW_XY]] * ew_x + values[:, gidx[M_KI_M_XY]] * memory[:, 3] + values[:, gidx[M_KD_OMEGA]] * d_x
    moment_y = -values[:, gidx[M_KR_XY]] * e_ry + values[:, gidx[M_KW_XY]] * ew_y + values[:, gidx[M_KI_M_XY]] * memory[:, 4] + values[:, gidx[M_KD_OMEGA]] * d_y
    moment_z = -values[:, gidx[M_KR_Z]] * e_rz + values[:, gidx[M_KW_Z]] * ew_z + values[:, gidx[M_KI_M_Z]] * memory[:, 5]

    limit = k[kc.MELLINGER_LIMIT]
    thrust = np.where(modes[:, sp.MODE_Z] == sp.DISABLE, values_sp[:, sp.THRUST], values[:, gidx[M_MASS_THRUST]] * current_thrust)
    off = thrust <= 0.0
    keep = np.where(off, 0.0, 1.0)
    control[:, 0] = _clamp(moment_x, limit) * keep
    control[:, 1] = _clamp(-moment_y, limit) * keep
    control[:, 2] = _clamp(-moment_z, limit) * keep
    control[:, 3] = np.minimum(np.maximum(thrust, 0.0), k[kc.CMD_MAX])
    memory[:, :] = memory * keep.reshape(n, 1)
