"""Full-state setpoints as the radio carries them (crazyflie-facts D.1 type 6): mm, mm/s, mm/s^2 in int16."""

from __future__ import annotations

import numpy as np

from sim.compiled import kernel

FULL_STATE_SCALE = 1000.0  # m -> mm on the wire
INT16_MAX = 32767


@kernel
def quantise_full_state(position, velocity, acceleration, wire):
    """wire (3, N, 3) := position, velocity, acceleration (N, 3) truncated to the wire's int16 steps, back in SI units.

    Returns the (N,) mask of drones whose nine values are all finite (the others' rows are not meaningful).
    """
    n = position.shape[0]
    finite = np.ones(n, dtype=np.bool_)
    for i in range(n):
        for axis in range(3):
            for row, source in enumerate((position, velocity, acceleration)):
                value = source[i, axis]
                if not np.isfinite(value):
                    finite[i] = False
                steps = min(max(np.trunc(value * FULL_STATE_SCALE), -INT16_MAX - 1.0), float(INT16_MAX))
                wire[row, i, axis] = steps / FULL_STATE_SCALE
    return finite
