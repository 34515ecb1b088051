"""Full-state setpoints on the wire (crazyflie-facts D.1 type 6): SI values as the int16 steps cflib sends.

cflib's Commander.send_full_state_setpoint truncates toward zero (int(value * 1000)). The cflib
backend's encoder and the simulator's radio both quantise with `wire_step`, so a mission flown in
process and the same mission over UDP command the drones with the same setpoints.
"""

from __future__ import annotations

import numpy as np

from cfswarm.jit import inlined_kernel, kernel

FULL_STATE_SCALE = 1000.0  # m, m/s, m/s^2 -> mm, mm/s, mm/s^2
INT16_MIN, INT16_MAX = -32768, 32767


@inlined_kernel
def wire_step(value: float) -> float:
    """The step cflib sends for one finite value in SI units, saturated to int16 (32 m is beyond any arena)."""
    return min(max(np.trunc(value * FULL_STATE_SCALE), float(INT16_MIN)), float(INT16_MAX))


@kernel
def wire_steps_into(values, steps):
    """steps (N, 3) int16 := values (N, 3), finite, in SI units, as the steps cflib sends."""
    for i in range(values.shape[0]):
        for axis in range(values.shape[1]):
            steps[i, axis] = np.int16(wire_step(values[i, axis]))
