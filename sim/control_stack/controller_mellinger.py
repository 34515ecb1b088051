"""The firmware's Mellinger controller (controller_mellinger.c) over drones, run at 500 Hz.

Geometric tracking on SO(3): a desired thrust vector from position, velocity and integral errors
plus the setpoint's acceleration feed forward, a desired attitude from it and the yaw, and
moments from the rotation error, the rate error (against the setpoint's rate feed forward) and
its derivative. Gains come from the ctrlMel params; the mass is the firmware's CF_MASS, which
does not count decks, and the integrators absorb the difference as on a real drone.
"""

from __future__ import annotations

import math

import numpy as np

from sim.control_stack.kernel_constants import KernelConstants
from sim.control_stack import setpoint as sp
from sim.control_stack.estimator import WorldEstimate
from sim.jit import inlined_kernel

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


@inlined_kernel
def _clamp(x, limit):
    return min(max(x, -limit), limit)


@inlined_kernel
def mellinger_controller(
    i: int, modes: np.ndarray, values_sp: np.ndarray, estimate: WorldEstimate, gyro_dps: np.ndarray,
    memory: np.ndarray, control: np.ndarray, values: np.ndarray, gidx: np.ndarray, k: KernelConstants,
) -> None:
    """One 500 Hz Mellinger update of drone i; writes control[i] (roll, pitch, yaw int16 commands, thrust).

    gyro_dps (3,) is drone i's body rate (deg/s, math signs); memory (N, 8) its integrators and the
    previous rate error; the estimate's yaw is its firmware roll/pitch/yaw's (estimate.rpy_fw).
    """
    est_pos, est_vel, est_quat, est_rpy_fw = estimate
    est_yaw_deg = est_rpy_fw[i, 2]
    dt = k.dt * k.attitude_divider
    g = gidx
    if modes[i, sp.MODE_Z] == sp.DISABLE and values_sp[i, sp.THRUST] <= 0.0:
        for j in range(4):
            control[i, j] = 0.0
        for j in range(N_MELLINGER_STATE):
            memory[i, j] = 0.0
        return
    r_error = [0.0, 0.0, 0.0]
    for axis in range(3):
        if modes[i, axis] == sp.ABS:
            r_error[axis] = values_sp[i, sp.POS_X + axis] - est_pos[i, axis]
    v_error = [values_sp[i, sp.VEL_X + axis] - est_vel[i, axis] for axis in range(3)]
    memory[i, 0] = _clamp(memory[i, 0] + r_error[0] * dt, values[i, g[M_IR_XY]])
    memory[i, 1] = _clamp(memory[i, 1] + r_error[1] * dt, values[i, g[M_IR_XY]])
    memory[i, 2] = _clamp(memory[i, 2] + r_error[2] * dt, values[i, g[M_IR_Z]])
    mass = values[i, g[M_MASS]]
    kp_xy, kd_xy, ki_xy = values[i, g[M_KP_XY]], values[i, g[M_KD_XY]], values[i, g[M_KI_XY]]
    tx = mass * values_sp[i, sp.ACC_X] + kp_xy * r_error[0] + kd_xy * v_error[0] + ki_xy * memory[i, 0]
    ty = mass * values_sp[i, sp.ACC_Y] + kp_xy * r_error[1] + kd_xy * v_error[1] + ki_xy * memory[i, 1]
    tz = (mass * (values_sp[i, sp.ACC_Z] + k.gravity) + values[i, g[M_KP_Z]] * r_error[2]
          + values[i, g[M_KD_Z]] * v_error[2] + values[i, g[M_KI_Z]] * memory[i, 2])

    if modes[i, sp.MODE_YAW] == sp.VELOCITY:
        yaw = math.radians(est_yaw_deg + values_sp[i, sp.RATE_YAW] * dt)
    elif modes[i, sp.MODE_YAW] == sp.ABS:
        yaw = math.radians(values_sp[i, sp.ATT_YAW])
    elif modes[i, sp.MODE_QUAT] == sp.ABS:
        qx, qy, qz, qw = values_sp[i, sp.QUAT_X], values_sp[i, sp.QUAT_Y], values_sp[i, sp.QUAT_Z], values_sp[i, sp.QUAT_W]
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    else:
        yaw = math.radians(est_yaw_deg)

    x, y, z, w = est_quat[i, 0], est_quat[i, 1], est_quat[i, 2], est_quat[i, 3]
    rot = (
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)),
        (2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)),
        (2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)),
    )
    current_thrust = tx * rot[0][2] + ty * rot[1][2] + tz * rot[2][2]
    norm = math.sqrt(tx * tx + ty * ty + tz * tz) + 1e-12
    zx, zy, zz = tx / norm, ty / norm, tz / norm
    cx, cy = math.cos(yaw), math.sin(yaw)
    yx, yy, yz = -zz * cy, zz * cx, zx * cy - zy * cx  # z_des x (cos yaw, sin yaw, 0)
    ynorm = math.sqrt(yx * yx + yy * yy + yz * yz) + 1e-12
    yx, yy, yz = yx / ynorm, yy / ynorm, yz / ynorm
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
    des = ((xx, yx, zx), (xy, yy, zy), (xz, yz, zz))
    # e_R = 1/2 vee(R_des^T R - R^T R_des)
    m21 = 0.0
    m02 = 0.0
    m10 = 0.0
    for c in range(3):
        m21 += des[c][2] * rot[c][1] - rot[c][2] * des[c][1]
        m02 += des[c][0] * rot[c][2] - rot[c][0] * des[c][2]
        m10 += des[c][1] * rot[c][0] - rot[c][1] * des[c][0]
    e_rx, e_ry, e_rz = 0.5 * m21, 0.5 * m02, 0.5 * m10

    ew_x = math.radians(values_sp[i, sp.RATE_ROLL]) - math.radians(gyro_dps[0])
    ew_y = -math.radians(values_sp[i, sp.RATE_PITCH]) - math.radians(gyro_dps[1])
    ew_z = math.radians(values_sp[i, sp.RATE_YAW]) - math.radians(gyro_dps[2])
    d_x = (ew_x - memory[i, 6]) / dt
    d_y = (ew_y - memory[i, 7]) / dt
    memory[i, 6], memory[i, 7] = ew_x, ew_y
    memory[i, 3] = _clamp(memory[i, 3] - e_rx * dt, values[i, g[M_IR_M_XY]])
    memory[i, 4] = _clamp(memory[i, 4] - e_ry * dt, values[i, g[M_IR_M_XY]])
    memory[i, 5] = _clamp(memory[i, 5] - e_rz * dt, values[i, g[M_IR_M_Z]])
    kr_xy, kw_xy, ki_m_xy, kd_omega = values[i, g[M_KR_XY]], values[i, g[M_KW_XY]], values[i, g[M_KI_M_XY]], values[i, g[M_KD_OMEGA]]
    moment_x = -kr_xy * e_rx + kw_xy * ew_x + ki_m_xy * memory[i, 3] + kd_omega * d_x
    moment_y = -kr_xy * e_ry + kw_xy * ew_y + ki_m_xy * memory[i, 4] + kd_omega * d_y
    moment_z = -values[i, g[M_KR_Z]] * e_rz + values[i, g[M_KW_Z]] * ew_z + values[i, g[M_KI_M_Z]] * memory[i, 5]

    if modes[i, sp.MODE_Z] == sp.DISABLE:
        thrust = values_sp[i, sp.THRUST]
    else:
        thrust = values[i, g[M_MASS_THRUST]] * current_thrust
    limit = k.mellinger_limit
    control[i, 0] = _clamp(moment_x, limit)
    control[i, 1] = _clamp(-moment_y, limit)
    control[i, 2] = _clamp(-moment_z, limit)
    control[i, 3] = min(max(thrust, 0.0), k.cmd_max)
