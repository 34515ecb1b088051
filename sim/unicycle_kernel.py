"""Controller samples of N LPV unicycles in one compiled call: target by mode, LPV tracking (Figure 3.5), RK4 of (3.1).

The compiled twin of cfswarm.lpv.unicycle_tracking.UnicycleTrackingLoop.step (the design library's
numpy reference, which may not use numba) plus the transport's choice of target by mode and its
height plan, for sim.unicycle: at ten agents numpy's per-call overhead on (N, 2) arrays cost
more than the arithmetic. Every array is advanced in place, so the records built once hold the
same arrays for the swarm's lifetime.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.agent_modes import FALLING, GROUND, HIGH_LEVEL, LANDING, SETPOINT
from sim.jit import inlined_kernel, kernel
from sim.kernel_records import borrowed_record
from sim.planned_segments import segment_axis, segment_powers


class UnicycleLoopState(NamedTuple):
    """The tracking loop's arrays: unicycle states (N, 5) [q_x, q_y, psi, v_n, omega], controller states (N, n_K),
    last inputs (N, 2) [f, tau_psi], schedule rho (N,)."""

    states: np.ndarray
    controller_states: np.ndarray
    inputs: np.ndarray
    schedule: np.ndarray


class UnicycleLoopConstants(NamedTuple):
    """The sampled controller on its grid (G,): A (G, n, n), B (G, n, 2), C (G, 2, n), D (G, 2, 2); the unicycle's
    mass (kg), yaw inertia (kg m^2) and handle distance d (m); the schedule's range, its filter gain per sample, the
    sample time (s); and the commander watchdog's level-out and shutdown times (s)."""

    grid: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    mass_kg: float
    yaw_inertia_kg_m2: float
    handle_distance_m: float
    schedule_low: float
    schedule_high: float
    schedule_gain: float
    sample_time: float
    level_out_s: float
    shutdown_s: float


@inlined_kernel
def _interpolation(grid, rho):
    """(lower, upper, share): rho clipped to the grid lies share of the way from grid[lower] to grid[upper]."""
    last = grid.shape[0] - 1
    rho = min(max(rho, grid[0]), grid[last])
    upper = 0
    while upper <= last and grid[upper] <= rho:
        upper += 1
    upper = min(max(upper, 1), last)
    lower = upper - 1
    return lower, upper, (rho - grid[lower]) / (grid[upper] - grid[lower])


@inlined_kernel
def _lpv_controller(loop, k, i, error_n, error_t, following):
    """[f, tau_psi] = C x_K + D e of agent i, and x_K := A x_K + B e, matrices interpolated at its schedule (2.12).

    following (>= n_K,) is scratch for the next controller state, written back once both products are done.
    """
    lower, upper, share = _interpolation(k.grid, loop.schedule[i])
    keep = 1.0 - share
    x = loop.controller_states[i]
    n = x.shape[0]
    force = torque = 0.0
    for row in range(2):
        feedback = 0.0
        for j in range(n):
            feedback += (keep * k.C[lower, row, j] + share * k.C[upper, row, j]) * x[j]
        direct = (keep * k.D[lower, row, 0] + share * k.D[upper, row, 0]) * error_n
        direct += (keep * k.D[lower, row, 1] + share * k.D[upper, row, 1]) * error_t
        if row == 0:
            force = feedback + direct
        else:
            torque = feedback + direct
    for row in range(n):
        carried = 0.0
        for j in range(n):
            carried += (keep * k.A[lower, row, j] + share * k.A[upper, row, j]) * x[j]
        driven = (keep * k.B[lower, row, 0] + share * k.B[upper, row, 0]) * error_n
        driven += (keep * k.B[lower, row, 1] + share * k.B[upper, row, 1]) * error_t
        following[row] = carried + driven
    for row in range(n):
        x[row] = following[row]
    return force, torque


@inlined_kernel
def _derivative(state, force, torque, k, out):
    """out := the time derivative of the dynamic unicycle (3.1) at state (5,) under [f, tau_psi]."""
    out[0] = state[3] * math.cos(state[2])
    out[1] = state[3] * math.sin(state[2])
    out[2] = state[4]
    out[3] = force / k.mass_kg
    out[4] = torque / k.yaw_inertia_kg_m2


@inlined_kernel
def _integrate(loop, k, i, force, torque, stages):
    """RK4 of (3.1) over one sample time for agent i, its input held; stages (5, 5) is scratch for k1..k4 and the probe."""
    h = k.sample_time
    state = loop.states[i]
    k1, k2, k3, k4, probe = stages[0], stages[1], stages[2], stages[3], stages[4]
    _derivative(state, force, torque, k, k1)
    for j in range(5):
        probe[j] = state[j] + 0.5 * h * k1[j]
    _derivative(probe, force, torque, k, k2)
    for j in range(5):
        probe[j] = state[j] + 0.5 * h * k2[j]
    _derivative(probe, force, torque, k, k3)
    for j in range(5):
        probe[j] = state[j] + h * k3[j]
    _derivative(probe, force, torque, k, k4)
    for j in range(5):
        state[j] = state[j] + (h / 6.0) * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j])


@inlined_kernel
def _track(loop, k, i, motion, active, scratch):
    """One sample of agent i's tracking loop towards motion (3, 2): target, its velocity, its acceleration (Figure 3.5).

    The body-frame error e~ = R_psi (r - q_d) drives the scheduled controller, the feed-forward keeps
    [v_n, v_t] = R_psi p_ref (3.3), and an inactive agent brakes to rest with its controller reset.
    """
    target, target_velocity, target_acceleration = motion[0], motion[1], motion[2]
    state = loop.states[i]
    d = k.handle_distance_m
    cos, sin = math.cos(state[2]), math.sin(state[2])
    dx = target[0] - (state[0] + d * cos)
    dy = target[1] - (state[1] + d * sin)
    force, torque = _lpv_controller(loop, k, i, cos * dx + sin * dy, -sin * dx + cos * dy, scratch[5])
    body_velocity_n = cos * target_velocity[0] + sin * target_velocity[1]
    body_velocity_t = -sin * target_velocity[0] + cos * target_velocity[1]
    body_rate_n = cos * target_acceleration[0] + sin * target_acceleration[1] + state[4] * body_velocity_t
    body_rate_t = -sin * target_acceleration[0] + cos * target_acceleration[1] - state[4] * body_velocity_n
    force += body_rate_n * k.mass_kg
    torque += body_rate_t * (k.yaw_inertia_kg_m2 / d)
    if not active:
        force = torque = 0.0
        loop.controller_states[i, :] = 0.0
    loop.inputs[i, 0], loop.inputs[i, 1] = force, torque
    _integrate(loop, k, i, force, torque, scratch[:5, :5])
    if not active:
        state[3] = state[4] = 0.0
        loop.schedule[i] = 0.0
    else:
        measured = min(max(d * state[4], k.schedule_low), k.schedule_high)
        loop.schedule[i] = loop.schedule[i] + k.schedule_gain * (measured - loop.schedule[i])


@kernel
def unicycle_samples(t, samples, agents, plan, loop, constants):
    """Advance every unicycle `samples` controller samples from time t (s); returns the time after them."""
    for _ in range(samples):
        _unicycle_sample(t, agents, plan, loop, constants)
        t += constants.sample_time
    return t


@inlined_kernel
def _unicycle_sample(t, agents, plan, loop, constants):
    """Advance every unicycle one controller sample from time t (s): watchdog, target by mode, track, height by the plan.

    A streamed q is the filter's position at the end of its tick, so between setpoints the handle
    point follows q - (T - age) p (sim.unicycle); past the watchdog's level-out it holds where it
    is, past its shutdown it falls. Under the high-level commander it follows the plan.
    """
    agents, plan, loop = borrowed_record(agents), borrowed_record(plan), borrowed_record(loop)
    k = constants
    d = k.handle_distance_m
    motion = np.empty((3, 2))  # target, its velocity, its acceleration
    powers = np.empty(8)  # of the normalised time on the planned segment
    scratch = np.empty((6, max(5, loop.controller_states.shape[1])))  # RK4 stages, then the next controller state
    for i in range(agents.mode.shape[0]):
        age = t - agents.last_setpoint[i]
        mode = agents.mode[i]
        if mode == SETPOINT and age > k.shutdown_s:
            mode = FALLING
        planner = mode == HIGH_LEVEL or mode == LANDING
        state = loop.states[i]
        if planner:
            segment_powers(plan, i, t, powers)
            for axis in range(2):
                motion[0, axis], motion[1, axis], motion[2, axis] = segment_axis(plan, i, axis, t, powers)
        else:
            lead = age - agents.stream_period[i]
            for axis in range(2):
                motion[0, axis] = agents.reference_position[i, axis] + agents.reference_velocity[i, axis] * lead
                motion[1, axis] = agents.reference_velocity[i, axis]
                motion[2, axis] = agents.reference_acceleration[i, axis]
        if mode == SETPOINT and age > k.level_out_s:  # the watchdog's level-out: hold where the handle point is
            motion[0, 0] = state[0] + d * math.cos(state[2])
            motion[0, 1] = state[1] + d * math.sin(state[2])
            motion[1:, :] = 0.0
        _track(loop, k, i, motion, planner or mode == SETPOINT, scratch)
        height, climb = agents.position[i, 2], 0.0
        if planner:
            height, climb, _ = segment_axis(plan, i, 2, t, powers)
        if mode == FALLING or mode == LANDING and t >= plan.t0[i] + plan.duration[i]:
            height = 0.0  # on the floor, not the plan's last 1e-14 m above it
            mode = GROUND
        cos, sin = math.cos(state[2]), math.sin(state[2])
        tangential = d * state[4]
        agents.position[i, 0] = state[0] + d * cos
        agents.position[i, 1] = state[1] + d * sin
        agents.position[i, 2] = height
        agents.velocity[i, 0] = state[3] * cos - tangential * sin
        agents.velocity[i, 1] = state[3] * sin + tangential * cos
        agents.velocity[i, 2] = climb
        if mode == GROUND:
            agents.velocity[i, :] = 0.0
        agents.mode[i] = mode
