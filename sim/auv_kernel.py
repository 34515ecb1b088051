"""Controller samples of N Hippocampus AUVs in one compiled call: target by mode, the LPV cascade (Figure 3.12) blended
with station keeping, RK4 of (3.13).

The compiled twin of cfswarm.lpv.auv_tracking.AuvTrackingLoop.step (the design library's numpy
reference, which may not use numba) plus the transport's choice of target by mode and its
kinematic launch and recovery, for sim.auv: numpy spent about 1 ms per sample on (N, 3) arrays and
the (N, G) interpolation of both controllers, so a 200 s mission of 20 AUVs took minutes. Every
array is advanced in place, so the records built once hold the same arrays for the swarm's lifetime.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.agent_modes import FALLING, GROUND, HIGH_LEVEL, LANDING, SETPOINT
from sim.jit import inlined_kernel, kernel
from sim.kernel_records import borrowed_record
from sim.planned_segments import segment_axis, segment_powers

HEADING_SPEED_M_S = 0.05  # cfswarm.lpv.auv_tracking's: below it the path frame keeps its last heading
MAX_AXES = 5  # scheduling parameters of the larger loop, rho_out of (3.14)
MIN_AXES = 3  # the interpolation sums eight of a cell's 2^k corners at a time


class ScheduledMatrices(NamedTuple):
    """A sampled scheduled controller (cfswarm.lpv.auv_controller.SampledScheduledController) as the kernel reads it:
    the grid's axes (k, P) padded with their last value, their sizes (k,), the flat index strides (k,) of the grid's
    points (the last axis fastest), and per point [A | B | C] flattened (G, n n + n n_e + n_u n)."""

    axes: np.ndarray
    sizes: np.ndarray
    strides: np.ndarray
    matrices: np.ndarray
    n_states: int
    n_errors: int
    n_controls: int


class AuvLoopState(NamedTuple):
    """The cascade's arrays (those of AuvTrackingLoop, stepped in place): plant states (N, 12) NED, inner and outer
    controller states (N, n_in), (N, n_out), last inputs (N, 4) [f, tau_phi, tau_theta, tau_psi], path heading chi (N,),
    the station keeping's heading (N,)."""

    states: np.ndarray
    inner_states: np.ndarray
    outer_states: np.ndarray
    inputs: np.ndarray
    path_heading: np.ndarray
    hold_heading: np.ndarray


class AuvLoopConstants(NamedTuple):
    """The two sampled controllers; (3.13)'s diagonal masses (3,), inertias (3,), damping (3,) and angular damping (3,),
    its buoyancy couple z_g m g (N m); the climb limit of the path frame and the pitch limit of the attitude reference
    (rad); the sample time (s); the commander watchdog's level-out and shutdown times (s); the reference speed above
    which the LPV loop acts alone (m/s), the hull's maximum speed (m/s) and its thrust (N); the station keeping's
    natural frequency (rad/s) and the radius within which it keeps its heading (m); the distance from the reference
    beyond which the LPV loop eases into the station keeping's pursuit (m)."""

    inner: ScheduledMatrices
    outer: ScheduledMatrices
    translational_mass: np.ndarray
    rotational_inertia: np.ndarray
    damping: np.ndarray
    angular_damping: np.ndarray
    restoring_moment: float
    climb_limit: float
    pitch_limit: float
    sample_time: float
    level_out_s: float
    shutdown_s: float
    tracking_speed: float
    max_speed: float
    max_thrust: float
    hold_frequency: float
    hold_radius: float
    pursuit_distance: float


@inlined_kernel
def _wrap(angle):
    """angle wrapped to [-pi, pi), as cfswarm.lpv.auv_tracking.wrap (Python's floored modulo)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@inlined_kernel
def _rotation(phi, theta, psi, out):
    """out (3, 3) := R_{phi theta psi} of (3.13), body -> NED."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    out[0, 0], out[0, 1], out[0, 2] = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    out[1, 0], out[1, 1], out[1, 2] = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    out[2, 0], out[2, 1], out[2, 2] = -st, ct * sf, ct * cf


@inlined_kernel
def _clip(value, low, high):
    """value held in [low, high], as np.clip."""
    return min(max(value, low), high)


@inlined_kernel
def _corners(controller, rho, points, weights, cell):
    """points, weights (2^k,) := the grid points of rho (k,)'s cell and their multilinear weights (ParameterGrid.weights).

    cell is scratch for the cell's lower indices (k,) and shares (k,).
    """
    count = controller.sizes.shape[0]
    lower, share = cell
    for j in range(count):
        last = controller.sizes[j] - 1
        value = _clip(rho[j], controller.axes[j, 0], controller.axes[j, last])
        upper = 0
        while upper <= last and controller.axes[j, upper] <= value:
            upper += 1
        upper = min(max(upper, 1), last)
        lower[j] = upper - 1
        below = controller.axes[j, upper - 1]
        share[j] = (value - below) / (controller.axes[j, upper] - below)
    for corner in range(1 << count):
        weight = 1.0
        point = 0
        for j in range(count):
            upper = (corner >> (count - 1 - j)) & 1
            weight *= share[j] if upper else 1.0 - share[j]
            point += (lower[j] + upper) * controller.strides[j]
        points[corner], weights[corner] = point, weight


@inlined_kernel
def _interpolate(controller, rho, active, cells, interpolated):
    """interpolated[i] := [A | B | C] at rho[i] (N, k) for every active agent i (N,), its cell's corners in turn.

    All agents in a row, as the grid's matrices they read are mostly the same ones (the grids have
    two or three points an axis): with 20 AUVs, about a tenth faster than each agent's whole cascade
    in turn. cells holds (N, 2^k) points and weights and a cell's scratch.
    """
    points, weights, cell = cells
    matrices = controller.matrices
    corners = 1 << controller.sizes.shape[0]
    length = matrices.shape[1]
    for i in range(active.shape[0]):
        if active[i]:
            _corners(controller, rho[i], points[i], weights[i], cell)
    for i in range(active.shape[0]):
        if not active[i]:
            continue
        total = interpolated[i]
        total[:] = 0.0
        for first in range(0, corners, 8):  # eight corners a pass over the row (a fifth faster), summed as one by one
            w0, w1, w2, w3 = weights[i, first], weights[i, first + 1], weights[i, first + 2], weights[i, first + 3]
            w4, w5, w6, w7 = weights[i, first + 4], weights[i, first + 5], weights[i, first + 6], weights[i, first + 7]
            r0, r1 = matrices[points[i, first]], matrices[points[i, first + 1]]
            r2, r3 = matrices[points[i, first + 2]], matrices[points[i, first + 3]]
            r4, r5 = matrices[points[i, first + 4]], matrices[points[i, first + 5]]
            r6, r7 = matrices[points[i, first + 6]], matrices[points[i, first + 7]]
            for entry in range(length):
                four = (((total[entry] + w0 * r0[entry]) + w1 * r1[entry]) + w2 * r2[entry]) + w3 * r3[entry]
                total[entry] = (((four + w4 * r4[entry]) + w5 * r5[entry]) + w6 * r6[entry]) + w7 * r7[entry]


@inlined_kernel
def _controller_step(controller, interpolated, x, errors, controls, following):
    """controls (n_u,) := C x and x := A x + B e for the interpolated [A | B | C]; following (>= n,) is scratch."""
    n, n_e = controller.n_states, controller.n_errors
    c_start = n * n + n * n_e
    for u in range(controller.n_controls):
        total = 0.0
        for j in range(n):
            total += interpolated[c_start + u * n + j] * x[j]
        controls[u] = total
    for row in range(n):
        carried = 0.0
        for j in range(n):
            carried += interpolated[row * n + j] * x[j]
        driven = 0.0
        for j in range(n_e):
            driven += interpolated[n * n + row * n_e + j] * errors[j]
        following[row] = carried + driven
    for row in range(n):
        x[row] = following[row]


@inlined_kernel
def _derivative(state, inputs, k, frame, out):
    """out (12,) := the time derivative of the nonlinear AUV (3.13) at state (12,) under inputs (4,); frame (3, 3) is scratch.

    The same terms in the same order as cfswarm.lpv.auv_model.auv_derivative.
    """
    phi, theta, psi = state[3], state[4], state[5]
    u, v, w = state[6], state[7], state[8]
    p, q, r = state[9], state[10], state[11]
    mass, inertia = k.translational_mass, k.rotational_inertia
    mu, mv, mw = u * mass[0], v * mass[1], w * mass[2]
    sp, sq, sr = p * inertia[0], q * inertia[1], r * inertia[2]
    damping, angular = k.damping, k.angular_damping
    force_x = -(q * mw - r * mv) + damping[0] * abs(u) * u + inputs[0]
    force_y = -(r * mu - p * mw) + damping[1] * abs(v) * v
    force_z = -(p * mv - q * mu) + damping[2] * abs(w) * w
    moment_x = -(q * sr - r * sq) - (v * mw - w * mv) + (angular[0] * abs(p) * p + inputs[1])
    moment_y = -(r * sp - p * sr) - (w * mu - u * mw) + (angular[1] * abs(q) * q + inputs[2])
    moment_z = -(p * sq - q * sp) - (u * mv - v * mu) + (angular[2] * abs(r) * r + inputs[3])
    moment_x -= k.restoring_moment * math.cos(theta) * math.sin(phi)
    moment_y -= k.restoring_moment * math.sin(theta)
    _rotation(phi, theta, psi, frame)
    for row in range(3):
        out[row] = frame[row, 0] * u + frame[row, 1] * v + frame[row, 2] * w
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    out[3] = 1.0 * p + sf * tt * q + cf * tt * r
    out[4] = 0.0 * p + cf * q + -sf * r
    out[5] = 0.0 * p + sf / ct * q + cf / ct * r
    out[6], out[7], out[8] = force_x / mass[0], force_y / mass[1], force_z / mass[2]
    out[9], out[10], out[11] = moment_x / inertia[0], moment_y / inertia[1], moment_z / inertia[2]


@inlined_kernel
def _integrate(state, inputs, k, stages, frame):
    """RK4 of (3.13) over one sample time, inputs (4,) held; stages (5, 12) is scratch for k1..k4 and the probe."""
    h = k.sample_time
    k1, k2, k3, k4, probe = stages[0], stages[1], stages[2], stages[3], stages[4]
    _derivative(state, inputs, k, frame, k1)
    for j in range(12):
        probe[j] = state[j] + 0.5 * h * k1[j]
    _derivative(probe, inputs, k, frame, k2)
    for j in range(12):
        probe[j] = state[j] + 0.5 * h * k2[j]
    _derivative(probe, inputs, k, frame, k3)
    for j in range(12):
        probe[j] = state[j] + h * k3[j]
    _derivative(probe, inputs, k, frame, k4)
    for j in range(12):
        state[j] = state[j] + (h / 6.0) * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j])
    state[3] = _wrap(state[3])
    state[5] = _wrap(state[5])


@inlined_kernel
def _path_frame(loop, k, i, velocity, frame):
    """frame (3, 3) := the path frame of agent i's NED reference velocity (3,): heading chi (kept while slow), climb gamma."""
    horizontal = math.hypot(velocity[0], velocity[1])
    speed = math.sqrt(velocity[0] * velocity[0] + velocity[1] * velocity[1] + velocity[2] * velocity[2])
    if horizontal > HEADING_SPEED_M_S:
        loop.path_heading[i] = math.atan2(velocity[1], velocity[0])
    climb = math.atan2(-velocity[2], horizontal) if speed > HEADING_SPEED_M_S else 0.0
    _rotation(0.0, _clip(climb, -k.climb_limit, k.climb_limit), loop.path_heading[i], frame)


class Workspace(NamedTuple):
    """One call's working memory, a row per agent where a phase of the sample hands it to the next: path frames
    (N, 3, 3); vectors (N, 7, 5): NED reference, its velocity, its acceleration, errors, schedule, controls, a
    projection; reference speed, commanded pitch and the blend of the LPV loop with station keeping (N, 3); who streams (N,); the cells' points and weights
    (N, 2^k) and a cell's scratch; both interpolated controllers (N, row); and a sample's scratch: attitude and
    relative rotations (2, 3, 3), RK4's stages (5, 12), the next controller state, the plan's powers (8,), a
    motion (3, 3)."""

    frames: np.ndarray
    vectors: np.ndarray
    scalars: np.ndarray
    active: np.ndarray
    cells: tuple
    outer: np.ndarray
    inner: np.ndarray
    rotations: np.ndarray
    stages: np.ndarray
    following: np.ndarray
    powers: np.ndarray
    motion: np.ndarray


@inlined_kernel
def _outer_errors(loop, k, i, work):
    """Agent i's path frame from its motion's velocity, and if it streams the outer loop's errors and schedule (3.14).

    An agent that does not stream gets no input and its controllers reset (AuvTrackingLoop.step).
    """
    state, motion, frame, vectors = loop.states[i], work.motion, work.frames[i], work.vectors[i]
    reference, velocity, acceleration = vectors[0], vectors[1], vectors[2]
    for axis in range(3):
        sign = 1.0 if axis == 0 else -1.0  # world (z up) -> NED
        reference[axis] = motion[0, axis] * sign
        velocity[axis] = motion[1, axis] * sign
        acceleration[axis] = motion[2, axis] * sign
    speed = math.sqrt(velocity[0] * velocity[0] + velocity[1] * velocity[1] + velocity[2] * velocity[2])
    scale = k.max_speed / max(speed, k.max_speed)  # the hull's maximum speed caps the reference's
    for axis in range(3):
        velocity[axis] = velocity[axis] * scale
    _path_frame(loop, k, i, velocity, frame)
    speed = min(speed, k.max_speed)
    work.scalars[i, 0] = speed
    blend = _smoothstep((speed - HEADING_SPEED_M_S) / (k.tracking_speed - HEADING_SPEED_M_S))
    ex, ey, ez = reference[0] - state[0], reference[1] - state[1], reference[2] - state[2]
    distance = math.sqrt(ex * ex + ey * ey + ez * ez)
    blend = blend * (1.0 - _smoothstep((distance - k.pursuit_distance) / k.pursuit_distance))
    work.scalars[i, 2] = blend
    if not work.active[i]:
        loop.inner_states[i, :] = 0.0
        loop.outer_states[i, :] = 0.0
        loop.inputs[i, :] = 0.0
        loop.hold_heading[i] = state[5]
        return
    errors, rho, projected = vectors[3], vectors[4], vectors[6]
    for axis in range(3):
        errors[axis] = blend * (frame[0, axis] * (reference[0] - state[0]) + frame[1, axis] * (reference[1] - state[1])
                                + frame[2, axis] * (reference[2] - state[2]))
    attitude = work.rotations[0]
    _rotation(state[3], state[4], state[5], attitude)
    for row in range(3):
        projected[row] = frame[0, row] * attitude[0, 0] + frame[1, row] * attitude[1, 0] + frame[2, row] * attitude[2, 0]
    rho[0] = -math.asin(_clip(projected[2], -1.0, 1.0))
    rho[1] = math.atan2(projected[1], projected[0])
    rho[2], rho[3], rho[4] = state[6], state[7], state[8]


@inlined_kernel
def _smoothstep(x):
    """0 below 0, 1 above 1, 3 x^2 - 2 x^3 between, as cfswarm.lpv.auv_tracking.smoothstep."""
    x = _clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@inlined_kernel
def _hold(loop, k, i, work):
    """Agent i's station keeping (AuvTrackingLoop.hold_command, not the thesis's): thrust, pitch and yaw references
    that turn the nearer end of the vehicle to its reference point and close it along its axis."""
    state, vectors, axis = loop.states[i], work.vectors[i], work.rotations[0]
    reference, velocity = vectors[0], vectors[1]
    _rotation(state[3], state[4], state[5], axis)
    ex, ey, ez = reference[0] - state[0], reference[1] - state[1], reference[2] - state[2]
    heading = state[5]
    ahead = ex * math.cos(heading) + ey * math.sin(heading)
    nearer = 1.0 if ahead >= 0.0 else -1.0
    if math.hypot(ex, ey) > k.hold_radius:
        loop.hold_heading[i] = math.atan2(nearer * ey, nearer * ex)
    along = ex * axis[0, 0] + ey * axis[1, 0] + ez * axis[2, 0]
    end = 1.0 if along >= 0.0 else -1.0
    climb = math.atan2(-end * ez, max(end * ahead, 0.0) + k.hold_radius)
    near = min(math.sqrt(ex * ex + ey * ey + ez * ez) / k.hold_radius, 1.0)
    closing = velocity[0] * axis[0, 0] + velocity[1] * axis[1, 0] + velocity[2] * axis[2, 0] - state[6]
    omega = k.hold_frequency
    return k.translational_mass[0] * (omega * omega * along + 2.0 * omega * closing), near**2 * climb, loop.hold_heading[i]


@inlined_kernel
def _attitude_errors(loop, k, i, work):
    """Agent i's outer controller: thrust with feed-forward, the attitude reference, and the inner loop's errors and schedule (3.15)."""
    state, frame, vectors = loop.states[i], work.frames[i], work.vectors[i]
    velocity, acceleration, errors, rho, controls, projected = vectors[1], vectors[2], vectors[3], vectors[4], vectors[5], vectors[6]
    _controller_step(k.outer, work.outer[i], loop.outer_states[i], errors, controls, work.following)
    speed = work.scalars[i, 0]
    along = (velocity[0] * acceleration[0] + velocity[1] * acceleration[1] + velocity[2] * acceleration[2]) / max(
        speed, HEADING_SPEED_M_S)
    loop.inputs[i, 0] = controls[0] + k.translational_mass[0] * along - k.damping[0] * speed * speed
    relative = work.rotations[1]
    _rotation(0.0, controls[1], controls[2], relative)
    for row in range(3):
        projected[row] = frame[row, 0] * relative[0, 0] + frame[row, 1] * relative[1, 0] + frame[row, 2] * relative[2, 0]
    pitch_reference = -math.asin(_clip(projected[2], -1.0, 1.0))
    yaw_reference = math.atan2(projected[1], projected[0])
    hold_thrust, hold_pitch, hold_yaw = _hold(loop, k, i, work)
    blend = work.scalars[i, 2]
    v, w, q, r = state[7], state[8], state[10], state[11]  # AuvTrackingLoop.thrust_cap
    coriolis = -(q * (w * k.translational_mass[2]) - r * (v * k.translational_mass[1]))
    steady = k.max_thrust * max(1.0 - (v**2 + w**2) / k.max_speed**2, 0.0)
    cap = max(steady - max(coriolis, 0.0), 0.0)
    loop.inputs[i, 0] = _clip(hold_thrust + blend * (loop.inputs[i, 0] - hold_thrust), -cap, cap)
    pitch_reference = _clip(hold_pitch + blend * (pitch_reference - hold_pitch), -k.pitch_limit, k.pitch_limit)
    work.scalars[i, 1] = pitch_reference
    yaw_reference = hold_yaw + blend * _wrap(yaw_reference - hold_yaw)
    errors[0] = _wrap(0.0 - state[3])
    errors[1] = _wrap(pitch_reference - state[4])
    errors[2] = _wrap(yaw_reference - state[5])
    rho[0], rho[1], rho[2], rho[3] = state[4], abs(state[9]), abs(state[10]), abs(state[11])


@inlined_kernel
def _torques(loop, k, i, work):
    """Agent i's inner controller plus the buoyancy couple of the commanded pitch and the Coriolis and Munk moments."""
    state, vectors, inputs = loop.states[i], work.vectors[i], loop.inputs[i]
    controls = vectors[5]
    _controller_step(k.inner, work.inner[i], loop.inner_states[i], vectors[3], controls, work.following)
    controls[1] += k.restoring_moment * math.sin(work.scalars[i, 1])
    mass, inertia = k.translational_mass, k.rotational_inertia
    u, v, w, p, q, r = state[6], state[7], state[8], state[9], state[10], state[11]
    inputs[1] = controls[0] + ((q * (r * inertia[2]) - r * (q * inertia[1])) + (v * (w * mass[2]) - w * (v * mass[1])))
    inputs[2] = controls[1] + ((r * (p * inertia[0]) - p * (r * inertia[2])) + (w * (u * mass[0]) - u * (w * mass[2])))
    inputs[3] = controls[2] + ((p * (q * inertia[1]) - q * (p * inertia[0])) + (u * (v * mass[1]) - v * (u * mass[0])))


@kernel
def auv_samples(t, samples, agents, plan, loop, constants):
    """Advance every AUV `samples` controller samples from time t (s); returns the time after them."""
    n, inner, outer = agents.mode.shape[0], constants.inner, constants.outer
    corners = 1 << max(inner.sizes.shape[0], outer.sizes.shape[0])
    work = Workspace(
        np.empty((n, 3, 3)), np.empty((n, 7, MAX_AXES)), np.empty((n, 3)), np.empty(n, dtype=np.bool_),
        (np.empty((n, corners), dtype=np.int64), np.empty((n, corners)), (np.empty(MAX_AXES, dtype=np.int64), np.empty(MAX_AXES))),
        np.empty((n, outer.matrices.shape[1])),
        np.empty((n, inner.matrices.shape[1])), np.empty((2, 3, 3)), np.empty((5, 12)),
        np.empty(max(inner.n_states, outer.n_states)), np.empty(8), np.empty((3, 3)),
    )
    for _ in range(samples):
        _auv_sample(t, agents, plan, loop, constants, work)
        t += constants.sample_time
    return t


@inlined_kernel
def _rest_at(state, x, y, z):
    """state (12,) := at rest and level at world position (x, y, z), its yaw kept (AuvTrackingLoop.states_at)."""
    heading = state[5]
    state[:] = 0.0
    state[0], state[1], state[2] = x, -y, -z
    state[5] = heading


@inlined_kernel
def _auv_sample(t, agents, plan, loop, constants, work):
    """Advance every AUV one controller sample from time t (s): watchdog, target by mode, the cascade, launch and recovery.

    A streamed q is the filter's position at the end of its tick, so between setpoints the centre of
    gravity follows q - (T - age) p (sim.auv); past the watchdog's level-out it holds where it is,
    past its shutdown it falls, which puts it on the floor at once. Under the high-level commander
    it is carried along the plan, level and at rest; on the ground it rests. The cascade runs in
    phases over all agents, so each controller's interpolations follow one another (_interpolate).
    """
    agents, plan, loop = borrowed_record(agents), borrowed_record(plan), borrowed_record(loop)
    k, work = borrowed_record(constants), borrowed_record(work)
    motion = work.motion
    n = agents.mode.shape[0]
    for i in range(n):
        age = t - agents.last_setpoint[i]
        if agents.mode[i] == SETPOINT and age > k.shutdown_s:
            agents.mode[i] = FALLING
        state = loop.states[i]
        if agents.mode[i] == SETPOINT and age > k.level_out_s:  # the watchdog's level-out: hold where the AUV is
            motion[0, 0], motion[0, 1], motion[0, 2] = state[0], -state[1], -state[2]
            motion[1:, :] = 0.0
        else:
            lead = age - agents.stream_period[i]
            for axis in range(3):
                motion[0, axis] = agents.reference_position[i, axis] + agents.reference_velocity[i, axis] * lead
                motion[1, axis] = agents.reference_velocity[i, axis]
                motion[2, axis] = agents.reference_acceleration[i, axis]
        work.active[i] = agents.mode[i] == SETPOINT
        _outer_errors(loop, k, i, work)
    _interpolate(k.outer, work.vectors[:, 4], work.active, work.cells, work.outer)
    for i in range(n):
        if work.active[i]:
            _attitude_errors(loop, k, i, work)
    _interpolate(k.inner, work.vectors[:, 4], work.active, work.cells, work.inner)
    for i in range(n):
        if work.active[i]:
            _torques(loop, k, i, work)
        state = loop.states[i]
        _integrate(state, loop.inputs[i], k, work.stages, work.rotations[0])
        mode = agents.mode[i]
        planner = mode == HIGH_LEVEL or mode == LANDING
        if planner:
            segment_powers(plan, i, t, work.powers)
            for axis in range(3):
                motion[0, axis], motion[1, axis], _ = segment_axis(plan, i, axis, t, work.powers)
            _rest_at(state, motion[0, 0], motion[0, 1], motion[0, 2])
        elif mode == GROUND or mode == FALLING:
            _rest_at(state, agents.position[i, 0], agents.position[i, 1], agents.position[i, 2])
        if mode == FALLING or mode == LANDING and t >= plan.t0[i] + plan.duration[i]:
            _rest_at(state, state[0], -state[1], 0.0)  # on the floor, not the plan's last 1e-14 m above it
            mode = GROUND
        agents.position[i, 0], agents.position[i, 1], agents.position[i, 2] = state[0], -state[1], -state[2]
        if planner:
            agents.velocity[i, :] = motion[1, :]
        else:
            body = work.rotations[0]
            _rotation(state[3], state[4], state[5], body)
            for axis in range(3):
                sign = 1.0 if axis == 0 else -1.0
                agents.velocity[i, axis] = (body[axis, 0] * state[6] + body[axis, 1] * state[7] + body[axis, 2] * state[8]) * sign
        if mode == GROUND:
            agents.velocity[i, :] = 0.0
        agents.mode[i] = mode
