"""What crosses the simulated radio each tick: full-state setpoints quantised as on the wire (crazyflie-facts
D.1 type 6: mm, mm/s, mm/s^2 in int16), and the estimate the drones stream back."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from cfswarm.setpoint_wire import FULL_STATE_SCALE, wire_step
from sim.control_stack import setpoint as sp
from sim.control_stack.commander import accept
from sim.jit import inlined_kernel, kernel

# Rows of the telemetry block (5, N, 3): what states() hands out, the truth, and the transport's own copy of the estimate.
POSITION, VELOCITY, TRUTH, KEPT_POSITION, KEPT_VELOCITY = range(5)


@inlined_kernel
def _quantise(position, velocity, acceleration, wire, finite):
    """wire (3, N, 3) := position, velocity, acceleration (N, 3) quantised as cflib sends them (cfswarm.setpoint_wire), back in SI units;
    finite (N,) := whether each drone's nine values are finite. Returns whether all are."""
    n = position.shape[0]
    everyone = True
    for i in range(n):
        finite[i] = True
        for axis in range(3):
            for row, source in enumerate((position, velocity, acceleration)):
                value = source[i, axis]
                if not np.isfinite(value):
                    finite[i] = False
                steps = wire_step(value)
                wire[row, i, axis] = steps / FULL_STATE_SCALE
        everyone = everyone and finite[i]
    return everyone


@kernel
def quantise_full_state(position, velocity, acceleration, wire, finite):
    """wire (3, N, 3) := position, velocity, acceleration (N, 3) quantised as cflib sends them (cfswarm.setpoint_wire), back in SI units.

    finite (N,) := whether each drone's nine values are finite (the others' rows are not meaningful);
    returns whether all are.
    """
    return _quantise(position, velocity, acceleration, wire, finite)


@kernel
def read_telemetry(state, rotation, truth, link_up, powered, block, live):
    """The estimate each drone streams (position, world velocity) and the truth beside it into block (5, N, 3).

    The estimate goes to rows POSITION, VELOCITY and again to KEPT_POSITION, KEPT_VELOCITY.
    state (N, 9) and rotation (N, 3, 3) are the Kalman filter's; live (N,) := link up, powered and
    a finite position estimate. Returns whether every drone is live.
    """
    everyone = True
    for i in range(state.shape[0]):
        finite = True
        for axis in range(3):
            position = state[i, axis]
            velocity = (
                rotation[i, axis, 0] * state[i, 3] + rotation[i, axis, 1] * state[i, 4] + rotation[i, axis, 2] * state[i, 5]
            )
            block[POSITION, i, axis] = block[KEPT_POSITION, i, axis] = position
            block[VELOCITY, i, axis] = block[KEPT_VELOCITY, i, axis] = velocity
            block[TRUTH, i, axis] = truth[i, axis]
            finite = finite and np.isfinite(position)
        live[i] = link_up[i] and powered[i] and finite
        everyone = everyone and live[i]
    return everyone


class Reception(NamedTuple):
    """The drones' radio side of a delivery: whose link is up (N,), when each last received a packet (N,) s, and
    whose commander accepted the setpoint (N,), the output."""

    link_up: np.ndarray
    last_packet: np.ndarray
    accepted: np.ndarray


@inlined_kernel
def _deliver(mask, position, velocity, acceleration, template, priority, t, commanded, reception):
    """deliver_full_state's work (its docstring)."""
    modes, values = template
    stored_modes, stored_values = commanded.modes, commanded.values
    link_up, last_packet, accepted = reception
    for i in range(mask.shape[0]):
        accepted[i] = False
        if mask[i] and link_up[i]:
            last_packet[i] = t
            if accept(i, priority, t, commanded):
                accepted[i] = True
                for m in range(sp.N_MODES):
                    stored_modes[i, m] = modes[m]
                for v in range(sp.N_VALUES):
                    stored_values[i, v] = values[v]
                for axis in range(3):
                    stored_values[i, sp.POS_X + axis] = position[i, axis]
                    stored_values[i, sp.VEL_X + axis] = velocity[i, axis]
                    stored_values[i, sp.ACC_X + axis] = acceleration[i, axis]


@kernel
def deliver_full_state(mask, position, velocity, acceleration, template, priority, t, commanded, reception):
    """Full-state setpoint packets to the drones in mask (N,): those whose link is up receive one at time t.

    A received packet is radio activity (reception.last_packet := t) and goes to the commander at
    `priority`; where it is accepted (reception.accepted) the stored setpoint becomes the row
    template (modes (7,), values (21,)) with position, velocity, acceleration (N, 3) filled in.
    """
    _deliver(mask, position, velocity, acceleration, template, priority, t, commanded, reception)


@kernel
def send_full_state(position, velocity, acceleration, wire, finite, mask, template, priority, t, commanded, reception):
    """quantise_full_state, then deliver_full_state of the quantised setpoints, in one call; nothing is delivered
    unless every reference is finite (returns whether they are)."""
    if not _quantise(position, velocity, acceleration, wire, finite):
        return False
    _deliver(mask, wire[0], wire[1], wire[2], template, priority, t, commanded, reception)
    return True
