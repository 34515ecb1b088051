"""The firmware's legacy power distribution (power_distribution_quadrotor.c): control -> four motor commands.

X layout: M1 front-right, M2 rear-right, M3 rear-left, M4 front-left; M1/M3 spin CCW, M2/M4 CW.
"""

from __future__ import annotations

import numpy as np

from sim import kernel_constants as kc
from sim.compiled import kernel


@kernel
def legacy_mixer(control, allowed, motor_cmd, k):
    """Motor commands (N,4) from control (N,4: roll, pitch, yaw int16, thrust); zero where motors are not allowed.

    m1 = T - r/2 + p/2 + y, m2 = T - r/2 - p/2 - y, m3 = T + r/2 - p/2 + y, m4 = T + r/2 + p/2 - y;
    an excess over 65535 is taken off all four, then each is clamped to 0..65535.
    """
    r = control[:, 0] / 2.0
    p = control[:, 1] / 2.0
    y = control[:, 2]
    t = control[:, 3]
    motor_cmd[:, 0] = t - r + p + y
    motor_cmd[:, 1] = t - r - p - y
    motor_cmd[:, 2] = t + r - p + y
    motor_cmd[:, 3] = t + r + p - y
    highest = np.maximum(np.maximum(motor_cmd[:, 0], motor_cmd[:, 1]), np.maximum(motor_cmd[:, 2], motor_cmd[:, 3]))
    excess = np.maximum(highest - k[kc.CMD_MAX], 0.0)
    on = np.where(allowed & (t > 0.0), 1.0, 0.0)
    for m in range(4):
        motor_cmd[:, m] = np.floor(np.minimum(np.maximum(motor_cmd[:, m] - excess, 0.0), k[kc.CMD_MAX])) * on
