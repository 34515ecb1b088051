"""Rigid-body dynamics of a Crazyflie: motors with first-order lag, thrust and torques, drag, gravity, floor.

State (truth, world frame, z up), rows of (N, .) arrays: position (N,3) m, velocity (N,3) m/s,
attitude quaternion (N,4 xyzw, body to world), body rates (N,3) rad/s, motor thrusts (N,4) N.
Thrust per motor follows the firmware's battery-compensated model: desired T = cmd/65535 *
THRUST_MAX, 0 below THRUST_MIN; yaw torque is T * THRUST2TORQUE with M1/M3 (CCW) pushing the body
clockwise. The floor is z = 0: a drone whose thrust cannot lift it rests there still, level
(yaw kept) when it came down on its feet, as it fell when it came down on its side or back.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.control_stack.kernel_constants import KernelConstants
from sim.jit import inlined_kernel

FEET_DOWN_COS = 0.5  # a drone touching down tilted less than 60 degrees lands on its feet


class Bodies(NamedTuple):
    """The true state of N bodies, and the body-frame specific force (N,3) m/s^2 an accelerometer on each reads."""

    pos: np.ndarray  # (N,3) m
    vel: np.ndarray  # (N,3) m/s
    quat: np.ndarray  # (N,4) xyzw, body to world
    omega: np.ndarray  # (N,3) rad/s, body rates
    specific_force: np.ndarray


class Motors(NamedTuple):
    """The four motors of N drones: commands (N,4) 0..65535, lagging thrusts (N,4) N, whether they may spin (N,),
    and the time (N,) s a motor last ran (the supervisor's flight detection reads it)."""

    cmd: np.ndarray
    thrust: np.ndarray
    allowed: np.ndarray
    last_on: np.ndarray


def resting_bodies(starts: np.ndarray, gravity: float) -> Bodies:
    """Bodies at rest, level, at starts (N,3), feeling gravity's reaction."""
    n = starts.shape[0]
    return Bodies(
        starts.copy(), np.zeros((n, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), np.zeros((n, 3)),
        np.tile([0.0, 0.0, gravity], (n, 1)),
    )


@inlined_kernel
def dynamics_step(i: int, bodies: Bodies, motors: Motors, k: KernelConstants) -> None:
    """Advance drone i's body one main-loop step (semi-implicit Euler) in place; writes the body-frame
    specific force bodies.specific_force[i] (m/s^2) an accelerometer would read."""
    pos, vel, quat, omega, specific_force = bodies
    motor_thrust, motor_cmd = motors.thrust, motors.cmd
    dt = k.dt
    thrust_max, thrust_min, alpha = k.thrust_max, k.thrust_min, k.motor_alpha
    for m in range(4):
        target = motor_cmd[i, m] / k.cmd_max * thrust_max
        if target < thrust_min:
            target = 0.0
        motor_thrust[i, m] += (target - motor_thrust[i, m]) * alpha
    f1, f2, f3, f4 = motor_thrust[i, 0], motor_thrust[i, 1], motor_thrust[i, 2], motor_thrust[i, 3]
    total = f1 + f2 + f3 + f4
    arm = k.arm / math.sqrt(2.0)
    tau_x = arm * (-f1 - f2 + f3 + f4)
    tau_y = arm * (-f1 + f2 + f3 - f4)
    tau_z = k.thrust_to_torque * (-f1 + f2 - f3 + f4)

    x, y, z, w = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
    r00, r01, r02 = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)
    r10, r11, r12 = 2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)
    r20, r21, r22 = 2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)
    vx, vy, vz = vel[i, 0], vel[i, 1], vel[i, 2]
    # body-frame force: drag on the body-frame velocity R^T v, plus the thrust along body z
    fbx = -k.drag_x * (r00 * vx + r10 * vy + r20 * vz)
    fby = -k.drag_y * (r01 * vx + r11 * vy + r21 * vz)
    fbz = -k.drag_z * (r02 * vx + r12 * vy + r22 * vz) + total
    mass = k.mass
    ax = (r00 * fbx + r01 * fby + r02 * fbz) / mass
    ay = (r10 * fbx + r11 * fby + r12 * fbz) / mass
    az = (r20 * fbx + r21 * fby + r22 * fbz) / mass - k.gravity

    ixx, iyy, izz = k.ixx, k.iyy, k.izz
    p, q, r = omega[i, 0], omega[i, 1], omega[i, 2]
    dp = (tau_x - (izz - iyy) * q * r) / ixx
    dq = (tau_y - (ixx - izz) * p * r) / iyy
    dr = (tau_z - (iyy - ixx) * p * q) / izz

    lifting = az > 0.0
    if pos[i, 2] <= 0.0 and not lifting:
        # resting on the floor, still, the floor carrying the weight: on its feet it settles level
        # (yaw kept); tipped past FEET_DOWN_COS it lies as it fell (on its side or back, tumbled)
        pos[i, 2] = 0.0
        for axis in range(3):
            vel[i, axis] = 0.0
            omega[i, axis] = 0.0
        if r22 > FEET_DOWN_COS:
            yaw_half = 0.5 * math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
            quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3] = 0.0, 0.0, math.sin(yaw_half), math.cos(yaw_half)
            x, y, z, w = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        # the floor took whatever velocity was left this step: the accelerometer feels that stop
        ax, ay, az = -vx / dt, -vy / dt, -vz / dt
    else:
        vel[i, 0] = vx + ax * dt
        vel[i, 1] = vy + ay * dt
        vel[i, 2] = vz + az * dt
        for axis in range(3):
            pos[i, axis] += vel[i, axis] * dt
        p, q, r = p + dp * dt, q + dq * dt, r + dr * dt
        omega[i, 0], omega[i, 1], omega[i, 2] = p, q, r
        nx = x + 0.5 * dt * (w * p + y * r - z * q)
        ny = y + 0.5 * dt * (w * q + z * p - x * r)
        nz = z + 0.5 * dt * (w * r + x * q - y * p)
        nw = w - 0.5 * dt * (x * p + y * q + z * r)
        norm = math.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
        x, y, z, w = nx / norm, ny / norm, nz / norm, nw / norm
        quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3] = x, y, z, w
        if pos[i, 2] < 0.0:
            # touching down: the floor stops the fall
            pos[i, 2] = 0.0
            if vel[i, 2] < 0.0:
                vel[i, 2] = 0.0
                az = -vz / dt  # the fall stopped within the step: the jolt the accelerometer reads

    # Accelerometer: specific force in the body frame, R^T (a + g e_z), with the updated attitude.
    gz = az + k.gravity
    specific_force[i, 0] = (1.0 - 2.0 * (y * y + z * z)) * ax + 2.0 * (x * y + z * w) * ay + 2.0 * (x * z - y * w) * gz
    specific_force[i, 1] = 2.0 * (x * y - z * w) * ax + (1.0 - 2.0 * (x * x + z * z)) * ay + 2.0 * (y * z + x * w) * gz
    specific_force[i, 2] = 2.0 * (x * z + y * w) * ax + 2.0 * (y * z - x * w) * ay + (1.0 - 2.0 * (x * x + y * y)) * gz
