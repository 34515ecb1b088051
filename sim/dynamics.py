"""Rigid-body dynamics of N Crazyflies: motors with first-order lag, thrust and torques, drag, gravity, floor.

State (truth, world frame, z up): position (N,3) m, velocity (N,3) m/s, attitude quaternion
(N,4 xyzw, body to world), body rates (N,3) rad/s, motor thrusts (N,4) N. Thrust per motor follows
the firmware's battery-compensated model: desired T = cmd/65535 * THRUST_MAX, 0 below THRUST_MIN;
yaw torque is T * THRUST2TORQUE with M1/M3 (CCW) pushing the body clockwise. The floor is z = 0: a
drone whose thrust cannot lift it rests there level (yaw kept) and still.
"""

from __future__ import annotations

import numpy as np

from sim import kernel_constants as kc
from sim.compiled import kernel


@kernel
def dynamics_step(pos, vel, quat, omega, motor_thrust, motor_cmd, specific_force, k):
    """Advance the bodies one main-loop step (semi-implicit Euler) in place; writes the body-frame
    specific force (N,3) m/s^2 an accelerometer would read."""
    dt = k[kc.DT]
    n = pos.shape[0]
    target = motor_cmd / k[kc.CMD_MAX] * k[kc.THRUST_MAX]
    target = np.where(target < k[kc.THRUST_MIN], 0.0, target)
    motor_thrust += (target - motor_thrust) * k[kc.MOTOR_ALPHA]
    f1, f2, f3, f4 = motor_thrust[:, 0], motor_thrust[:, 1], motor_thrust[:, 2], motor_thrust[:, 3]
    total = f1 + f2 + f3 + f4
    arm = k[kc.ARM] / np.sqrt(2.0)
    tau_x = arm * (-f1 - f2 + f3 + f4)
    tau_y = arm * (-f1 + f2 + f3 - f4)
    tau_z = k[kc.THRUST_TO_TORQUE] * (-f1 + f2 - f3 + f4)

    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    r02 = 2.0 * (x * z + y * w)
    r12 = 2.0 * (y * z - x * w)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    # body-frame velocity for drag: v_b = R^T v
    r00 = 1.0 - 2.0 * (y * y + z * z)
    r01 = 2.0 * (x * y - z * w)
    r10 = 2.0 * (x * y + z * w)
    r11 = 1.0 - 2.0 * (x * x + z * z)
    r20 = 2.0 * (x * z - y * w)
    r21 = 2.0 * (y * z + x * w)
    vbx = r00 * vel[:, 0] + r10 * vel[:, 1] + r20 * vel[:, 2]
    vby = r01 * vel[:, 0] + r11 * vel[:, 1] + r21 * vel[:, 2]
    vbz = r02 * vel[:, 0] + r12 * vel[:, 1] + r22 * vel[:, 2]
    dbx = -k[kc.DRAG_X] * vbx
    dby = -k[kc.DRAG_Y] * vby
    dbz = -k[kc.DRAG_Z] * vbz + total
    mass = k[kc.MASS]
    acc = np.empty((n, 3))
    acc[:, 0] = (r00 * dbx + r01 * dby + r02 * dbz) / mass
    acc[:, 1] = (r10 * dbx + r11 * dby + r12 * dbz) / mass
    acc[:, 2] = (r20 * dbx + r21 * dby + r22 * dbz) / mass - k[kc.GRAVITY]

    ixx, iyy, izz = k[kc.IXX], k[kc.IYY], k[kc.IZZ]
    p, q, r = omega[:, 0], omega[:, 1], omega[:, 2]
    dp = (tau_x - (izz - iyy) * q * r) / ixx
    dq = (tau_y - (ixx - izz) * p * r) / iyy
    dr = (tau_z - (iyy - ixx) * p * q) / izz

    resting_before = pos[:, 2] <= 0.0
    lifting = acc[:, 2] > 0.0
    held = resting_before & ~lifting
    free = np.where(held, 0.0, 1.0)
    vel += acc * dt * free.reshape(n, 1)
    pos += vel * dt
    omega[:, 0] = (p + dp * dt) * free
    omega[:, 1] = (q + dq * dt) * free
    omega[:, 2] = (r + dr * dt) * free
    p, q, r = omega[:, 0], omega[:, 1], omega[:, 2]
    nx = x + 0.5 * dt * (w * p + y * r - z * q)
    ny = y + 0.5 * dt * (w * q + z * p - x * r)
    nz = z + 0.5 * dt * (w * r + x * q - y * p)
    nw = w - 0.5 * dt * (x * p + y * q + z * r)
    norm = np.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
    quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3] = nx / norm, ny / norm, nz / norm, nw / norm

    # Floor contact: below z = 0 the drone stops falling; one that cannot lift off lies level and still.
    below = pos[:, 2] < 0.0
    pos[:, 2] = np.where(below, 0.0, pos[:, 2])
    vel[:, 2] = np.where(below & (vel[:, 2] < 0.0), 0.0, vel[:, 2])
    landed = (below | held) & ~lifting
    still = np.where(landed, 0.0, 1.0)
    vel[:, 0] *= still
    vel[:, 1] *= still
    vel[:, 2] *= still
    omega[:, 0] *= still
    omega[:, 1] *= still
    omega[:, 2] *= still
    yaw_half = 0.5 * np.arctan2(2.0 * (quat[:, 3] * quat[:, 2] + quat[:, 0] * quat[:, 1]),
                                1.0 - 2.0 * (quat[:, 1] ** 2 + quat[:, 2] ** 2))
    quat[:, 0] = np.where(landed, 0.0, quat[:, 0])
    quat[:, 1] = np.where(landed, 0.0, quat[:, 1])
    quat[:, 2] = np.where(landed, np.sin(yaw_half), quat[:, 2])
    quat[:, 3] = np.where(landed, np.cos(yaw_half), quat[:, 3])
    acc[:, 0] *= still
    acc[:, 1] *= still
    acc[:, 2] = np.where(landed, 0.0, acc[:, 2])

    # Accelerometer: specific force in the body frame, R^T (a + g e_z), using the updated attitude.
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    ax, ay, az = acc[:, 0], acc[:, 1], acc[:, 2] + k[kc.GRAVITY]
    specific_force[:, 0] = (1.0 - 2.0 * (y * y + z * z)) * ax + 2.0 * (x * y + z * w) * ay + 2.0 * (x * z - y * w) * az
    specific_force[:, 1] = 2.0 * (x * y - z * w) * ax + (1.0 - 2.0 * (x * x + z * z)) * ay + 2.0 * (y * z + x * w) * az
    specific_force[:, 2] = 2.0 * (x * z + y * w) * ax + 2.0 * (y * z - x * w) * ay + (1.0 - 2.0 * (x * x + y * y)) * az
