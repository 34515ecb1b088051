"""The firmware's PID object (src/utils/src/pid.c) vectorised over drones: one axis, N drones per call."""

from __future__ import annotations

import numpy as np

from sim.compiled import kernel


@kernel
def pid_from_error(error, desired, integ, prev_error, kp, ki, kd, kff, dt, i_limit, output_limit):
    """One pidUpdate over drones (all (N,)); updates integ and prev_error in place and returns the output.

    P on the error, D on the error difference (no derivative filter: the modelled gains have it
    off), the integral clamped to +-i_limit when i_limit > 0, feed-forward kff * desired, and the
    sum clamped to +-output_limit where output_limit > 0.
    """
    derivative = (error - prev_error) / dt
    integ += error * dt
    if i_limit > 0.0:
        integ[:] = np.minimum(np.maximum(integ, -i_limit), i_limit)
    output = kp * error + ki * integ + kd * derivative + kff * desired
    limited = np.minimum(np.maximum(output, -output_limit), output_limit)
    output = np.where(output_limit > 0.0, limited, output)
    prev_error[:] = error
    return output
