"""The firmware's legacy power distribution (power_distribution_quadrotor.c): control -> four motor commands.

X layout: M1 front-right, M2 rear-right, M3 rear-left, M4 front-left; M1/M3 spin CCW, M2/M4 CW.
"""

from __future__ import annotations

import math

import numpy as np

from sim.control_stack.kernel_constants import KernelConstants
from sim.jit import inlined_kernel


@inlined_kernel
def legacy_mixer(i: int, control: np.ndarray, allowed: np.ndarray, motor_cmd: np.ndarray, k: KernelConstants) -> None:
    """Drone i's motor commands motor_cmd[i] (4,) from control[i] (roll, pitch, yaw int16, thrust); 0 if not allowed.

    m1 = T - r/2 + p/2 + y, m2 = T - r/2 - p/2 - y, m3 = T + r/2 - p/2 + y, m4 = T + r/2 + p/2 - y;
    an excess over 65535 is taken off all four, then each is clamped to 0..65535.
    """
    r = control[i, 0] / 2.0
    p = control[i, 1] / 2.0
    y = control[i, 2]
    t = control[i, 3]
    if not allowed[i] or t <= 0.0:
        for m in range(4):
            motor_cmd[i, m] = 0.0
        return
    m1 = t - r + p + y
    m2 = t - r - p - y
    m3 = t + r - p + y
    m4 = t + r + p - y
    cmd_max = k.cmd_max
    excess = max(max(max(m1, m2), max(m3, m4)) - cmd_max, 0.0)
    motor_cmd[i, 0] = math.floor(min(max(m1 - excess, 0.0), cmd_max))
    motor_cmd[i, 1] = math.floor(min(max(m2 - excess, 0.0), cmd_max))
    motor_cmd[i, 2] = math.floor(min(max(m3 - excess, 0.0), cmd_max))
    motor_cmd[i, 3] = math.floor(min(max(m4 - excess, 0.0), cmd_max))
