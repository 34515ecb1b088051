"""The firmware's PID object (src/utils/src/pid.c) for one axis of one drone, inside the compiled loop."""

from __future__ import annotations

import numpy as np

from sim.jit import inlined_kernel


@inlined_kernel
def pid_update(
    i: int, axis: int, error: float, desired: float, integ: np.ndarray, prev_error: np.ndarray,
    gains: tuple[float, float, float, float], dt: float, i_limit: float, output_limit: float,
) -> float:
    """One pidUpdate of drone i's PID `axis` (integ, prev_error: (N, axes) memory) with gains (kp, ki, kd, kff);
    returns the output.

    P on the error, D on the error difference (no derivative filter: the modelled gains have it
    off), the integral clamped to +-i_limit when i_limit > 0, feed-forward kff * desired, and the
    sum clamped to +-output_limit when output_limit > 0.
    """
    kp, ki, kd, kff = gains
    derivative = (error - prev_error[i, axis]) / dt
    integral = integ[i, axis] + error * dt
    if i_limit > 0.0:
        integral = min(max(integral, -i_limit), i_limit)
    integ[i, axis] = integral
    output = kp * error + ki * integral + kd * derivative + kff * desired
    if output_limit > 0.0:
        output = min(max(output, -output_limit), output_limit)
    prev_error[i, axis] = error
    return output
