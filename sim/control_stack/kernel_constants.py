"""The constants vector the compiled 1 kHz loop reads, packed from firmware_params with named slots."""

from __future__ import annotations

import numpy as np

from firmware_params import CrazyflieConstants

MASS = 0
GRAVITY = 1
ARM = 2
IXX = 3
IYY = 4
IZZ = 5
THRUST_MAX = 6
THRUST_MIN = 7
THRUST_TO_TORQUE = 8
MOTOR_ALPHA = 9
DRAG_X = 10
DRAG_Y = 11
DRAG_Z = 12
CMD_MAX = 13
INT16_LIMIT = 14
MELLINGER_LIMIT = 15
POS_ILIMIT = 16
ROLL_ILIMIT = 17
PITCH_ILIMIT = 18
YAW_ILIMIT = 19
ROLLRATE_ILIMIT = 20
PITCHRATE_ILIMIT = 21
YAWRATE_ILIMIT = 22
VEL_OVERHEAD = 23
RP_OVERHEAD = 24
THRUST_SCALE = 25
MIN_Z_VEL_LIMIT = 26
DT = 27
POSITION_DIVIDER = 28
ATTITUDE_DIVIDER = 29
SIZE = 30


def pack_kernel_constants(c: CrazyflieConstants) -> np.ndarray:
    """(SIZE,) float vector of the constants, in the slot order above; the motor lag is discretised at the main-loop rate."""
    dt = 1.0 / c.rate_main_loop_hz
    v = np.zeros(SIZE)
    v[MASS], v[GRAVITY], v[ARM] = c.mass_kg, c.gravity_mps2, c.arm_length_m
    v[IXX], v[IYY], v[IZZ] = c.inertia_kgm2
    v[THRUST_MAX], v[THRUST_MIN], v[THRUST_TO_TORQUE] = c.thrust_max_n, c.thrust_min_n, c.thrust_to_torque_m
    v[MOTOR_ALPHA] = 1.0 - np.exp(-dt / c.motor_time_constant_s)
    v[DRAG_X], v[DRAG_Y], v[DRAG_Z] = c.linear_drag_nspm
    v[CMD_MAX], v[INT16_LIMIT], v[MELLINGER_LIMIT] = c.motor_command_max, c.mixer_int16_limit, c.mellinger_moment_limit
    v[POS_ILIMIT] = c.position_integration_limit
    v[ROLL_ILIMIT], v[PITCH_ILIMIT], v[YAW_ILIMIT] = c.attitude_integration_limit_deg
    v[ROLLRATE_ILIMIT], v[PITCHRATE_ILIMIT], v[YAWRATE_ILIMIT] = c.rate_integration_limit_dps
    v[VEL_OVERHEAD], v[RP_OVERHEAD] = c.velocity_limit_overhead, c.roll_pitch_limit_overhead
    v[THRUST_SCALE], v[MIN_Z_VEL_LIMIT] = c.thrust_scale, c.min_z_velocity_limit_mps
    v[DT] = dt
    v[POSITION_DIVIDER] = round(c.rate_main_loop_hz / c.rate_position_hz)
    v[ATTITUDE_DIVIDER] = round(c.rate_main_loop_hz / c.rate_attitude_hz)
    return v
