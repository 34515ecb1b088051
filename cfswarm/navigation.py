"""Gamma-agent laws for the three scalar-field missions (5.11), (5.16), (5.21) and navigational feedback (5.9)/(5.10).

All laws act on the signed field the swarm minimises (Remark 5.1) and take arrays over
agents: gradients (N, m), Hessians (N, m, m), velocities (N, m). They are written once, as
compiled per-agent kernels, because the shared gamma-agent of a few drones runs them every
tick, where numpy's per-call overhead would be most of the cost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from cfswarm.jit import inlined_kernel, kernel

SOURCE_SEEKING = "source_seeking"
LEVEL_TRACKING = "level_tracking"
LEVEL_MONITORING = "level_monitoring"
MISSION_KINDS = (SOURCE_SEEKING, LEVEL_TRACKING, LEVEL_MONITORING)
GRADIENT_FLOOR = 1e-9
_SOURCE_CODE = MISSION_KINDS.index(SOURCE_SEEKING)  # the kind as the compiled laws take it
_TRACKING_CODE = MISSION_KINDS.index(LEVEL_TRACKING)
MONITORING_CODE = MISSION_KINDS.index(LEVEL_MONITORING)


class LawGains(NamedTuple):
    """A gamma-agent law as the compiled kernels take it: the kind's index in MISSION_KINDS and its gains."""

    kind: int
    mu: float
    beta: float
    psi_ref: float
    speed: float


@dataclass(frozen=True)
class MissionLaw:
    """One gamma-agent law with its gains: mu, beta, and for level missions psi_ref (signed) and speed alpha."""

    kind: str
    mu: float
    beta: float
    psi_ref: float = 0.0
    speed: float = 0.0

    @property
    def gains(self) -> LawGains:
        """The law as the compiled kernels take it."""
        return LawGains(MISSION_KINDS.index(self.kind), self.mu, self.beta, self.psi_ref, self.speed)

    def acceleration(self, psi: np.ndarray, gradient: np.ndarray, hessian: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """u_r of the mission's law at states (psi (N,), grad (N, m), H (N, m, m), p (N, m)); (N, m)."""
        out = np.zeros(gradient.shape)
        add_accelerations(self.gains, np.asarray(psi, dtype=float), gradient, hessian, velocity, out)
        return out


@inlined_kernel
def _law(kind, mu, beta, psi_ref, speed, psi, gradient, hessian, velocity, out):
    """out (m,) := u_r of one agent: (5.11) source seeking, (5.16) level tracking, (5.21) level monitoring.

    (5.21) steers p towards p_ref = alpha R g / |g| (R turns the horizontal part 90 degrees
    counter-clockwise) and feeds forward dp_ref/dt = alpha R (I - n n') H p / |g| along the
    motion; both vanish where the gradient does.
    """
    m = gradient.shape[0]
    error = psi - psi_ref
    squared = 0.0
    for k in range(m):
        squared += gradient[k] * gradient[k]
    norm = math.sqrt(squared)
    safe = max(norm, GRADIENT_FLOOR)
    along = 0.0  # n . H p, the rate of |g| along the motion
    for k in range(m):
        rate = 0.0
        for j in range(m):
            rate += hessian[k, j] * velocity[j]
        out[k] = rate  # H p for now
        along += gradient[k] / safe * rate
    if kind == _SOURCE_CODE:
        for k in range(m):
            out[k] = -mu * gradient[k] - beta * out[k]
    elif kind == _TRACKING_CODE:
        for k in range(m):
            out[k] = -mu * error * gradient[k] - beta * out[k]
    else:  # level monitoring
        moving = norm > GRADIENT_FLOOR
        rate_x = speed * (out[0] - along * gradient[0] / safe) / safe
        rate_y = speed * (out[1] - along * gradient[1] / safe) / safe
        for k in range(m):
            reference = 0.0
            feed_forward = 0.0
            if moving and k == 0:
                reference = -speed * gradient[1] / safe
                feed_forward = -rate_y
            elif moving and k == 1:
                reference = speed * gradient[0] / safe
                feed_forward = rate_x
            out[k] = -mu * error * gradient[k] - beta * (velocity[k] - reference) + feed_forward


@kernel
def add_accelerations(law, psi, gradient, hessian, velocity, u):
    """u (N, m) += the law (LawGains) of every agent at its own state."""
    m = gradient.shape[1]
    own = np.empty(m)
    for i in range(gradient.shape[0]):
        _law(law.kind, law.mu, law.beta, law.psi_ref, law.speed, psi[i], gradient[i], hessian[i], velocity[i], own)
        for k in range(m):
            u[i, k] += own[k]


@kernel
def circulation_frame(law, gradient, velocity):
    """Velocities (K, m) relative to each agent's own reference p_ref = alpha R g / |g| of (5.21) in level monitoring.

    Agents spread round a closed curve each follow their own p_ref, so their velocities differ in
    direction; velocity matching (5.3) on these relative velocities keeps its consensus and no longer
    brakes the circulation. Where the gradient vanishes p_ref does too; other missions keep velocity.
    """
    if law.kind != MONITORING_CODE:
        return velocity
    relative = velocity.copy()
    for i in range(gradient.shape[0]):
        norm = math.sqrt(gradient[i, 0] * gradient[i, 0] + gradient[i, 1] * gradient[i, 1])
        if norm > GRADIENT_FLOOR:
            relative[i, 0] += law.speed * gradient[i, 1] / norm
            relative[i, 1] -= law.speed * gradient[i, 0] / norm
    return relative


class GammaAgent(NamedTuple):
    """A shared virtual gamma-agent (5.8): one (q_r, p_r) the whole flock follows, integrated by the ground station."""

    position: np.ndarray  # (m,)
    velocity: np.ndarray  # (m,)


class GammaFollowing(NamedTuple):
    """How the flock follows the shared gamma-agent: the feedback gains c1, c2 of (5.10), the leash, the speed cap,
    and whether the flock's estimates are carried to q_r by a first-order Taylor step."""

    c1: float
    c2: float
    leash: float
    max_speed: float
    taylor: bool


@kernel
def follow_gamma_agent(dt, law, following, gamma, x, v, signed_psi, gradient, hessian, u):
    """Advance the shared gamma-agent (GammaAgent, its arrays (m,) in place) one tick and add (5.10) to u (K, m).

    The flock's mean psi and gradient, taken at its centroid, are carried to q_r by a first-order
    Taylor step when `taylor` (a known Hessian; with the identity stand-in that step would have
    the wrong scale) and the mean Hessian is used, else the first agent's (the identity). The
    gamma-agent moves by semi-implicit Euler with the drones' speed cap, and q_r is kept within
    `leash` of the centroid: nobody measures the field farther out, and a gamma-agent that ran
    ahead of a lagging flock would otherwise coast past the source on the flock's gradient.
    """
    position = gamma.position
    velocity = gamma.velocity
    taylor = following.taylor
    k, m = x.shape
    centroid = np.zeros(m)
    mean_gradient = np.zeros(m)
    mean_hessian = np.zeros((m, m))
    psi = 0.0
    for i in range(k):
        psi += signed_psi[i]
        for a in range(m):
            centroid[a] += x[i, a]
            mean_gradient[a] += gradient[i, a]
            if taylor:
                for b in range(m):
                    mean_hessian[a, b] += hessian[i, a, b]
    psi /= k
    for a in range(m):
        centroid[a] /= k
        mean_gradient[a] /= k
        for b in range(m):
            mean_hessian[a, b] = mean_hessian[a, b] / k if taylor else hessian[0, a, b]
    if taylor:
        carried = np.empty(m)
        for a in range(m):
            offset = position[a] - centroid[a]
            psi += mean_gradient[a] * offset
            carried[a] = mean_gradient[a]
            for b in range(m):
                carried[a] += mean_hessian[a, b] * (position[b] - centroid[b])
        mean_gradient[:] = carried
    u_r = np.empty(m)
    _law(law.kind, law.mu, law.beta, law.psi_ref, law.speed, psi, mean_gradient, mean_hessian, velocity, u_r)
    new_velocity = np.empty(m)
    squared = 0.0
    for a in range(m):
        new_velocity[a] = velocity[a] + dt * u_r[a]
        squared += new_velocity[a] * new_velocity[a]
    speed_now = math.sqrt(squared)
    if speed_now > following.max_speed:
        for a in range(m):
            new_velocity[a] *= following.max_speed / speed_now
    squared = 0.0
    for a in range(m):
        u_r[a] = (new_velocity[a] - velocity[a]) / dt
        velocity[a] = new_velocity[a]
        position[a] += dt * velocity[a]
        squared += (position[a] - centroid[a]) ** 2
    distance = math.sqrt(squared)
    if distance > following.leash:
        for a in range(m):
            position[a] = centroid[a] + (position[a] - centroid[a]) * (following.leash / distance)
    for i in range(k):
        for a in range(m):
            u[i, a] += -following.c1 * (x[i, a] - position[a]) - following.c2 * (v[i, a] - velocity[a]) + u_r[a]
