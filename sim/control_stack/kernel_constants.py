"""The constants the compiled 1 kHz loop reads, as one named record packed from firmware_params."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from firmware_params import CrazyflieConstants


class KernelConstants(NamedTuple):
    """Body, motor, mixer and controller constants of the 1 kHz loop (SI units, motor commands 0..65535).

    Every field is a float, so the compiled loop reads them as it read the slots of a float vector.
    """

    mass: float
    gravity: float
    arm: float
    ixx: float
    iyy: float
    izz: float
    thrust_max: float
    thrust_min: float
    thrust_to_torque: float
    motor_alpha: float  # the motor lag discretised at the main-loop rate: 1 - exp(-dt / tau)
    drag_x: float
    drag_y: float
    drag_z: float
    cmd_max: float
    int16_limit: float
    mellinger_limit: float
    pos_ilimit: float
    roll_ilimit: float
    pitch_ilimit: float
    yaw_ilimit: float
    rollrate_ilimit: float
    pitchrate_ilimit: float
    yawrate_ilimit: float
    vel_overhead: float
    rp_overhead: float
    thrust_scale: float
    min_z_vel_limit: float
    dt: float
    position_divider: float
    attitude_divider: float


def pack_kernel_constants(c: CrazyflieConstants) -> KernelConstants:
    """The record of the constants; the motor lag is discretised at the main-loop rate."""
    dt = 1.0 / c.rate_main_loop_hz
    ixx, iyy, izz = c.inertia_kgm2
    drag_x, drag_y, drag_z = c.linear_drag_nspm
    roll_i, pitch_i, yaw_i = c.attitude_integration_limit_deg
    rollrate_i, pitchrate_i, yawrate_i = c.rate_integration_limit_dps
    values = (
        c.mass_kg, c.gravity_mps2, c.arm_length_m, ixx, iyy, izz, c.thrust_max_n, c.thrust_min_n, c.thrust_to_torque_m,
        1.0 - np.exp(-dt / c.motor_time_constant_s), drag_x, drag_y, drag_z,
        c.motor_command_max, c.mixer_int16_limit, c.mellinger_moment_limit, c.position_integration_limit,
        roll_i, pitch_i, yaw_i, rollrate_i, pitchrate_i, yawrate_i,
        c.velocity_limit_overhead, c.roll_pitch_limit_overhead, c.thrust_scale, c.min_z_velocity_limit_mps, dt,
        round(c.rate_main_loop_hz / c.rate_position_hz), round(c.rate_main_loop_hz / c.rate_attitude_hz),
    )
    return KernelConstants(*(float(value) for value in values))
