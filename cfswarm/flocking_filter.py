"""The virtual layer (5.27): a flocking filter that integrates its own (q, p) from the drones' measured (x, v).

Each tick: p_dot = -grad V(x) - (L(x) + c I) v + u_gamma(x, v) (5.3)/(5.27), with the
navigational term from the mission's gamma-agent law on the field gradient (true or estimated
from neighbours, Algorithms 2/3). The filter's (q, p, p_dot) are the drones' position, velocity
and acceleration references. Everything is arrays over agents.

Navigation modes:
- "per_agent" (default): every agent applies the mission law to its own gradient estimate at its
  own measured position (Algorithm 2/3 step 3). This is what the flight experiment does and
  needs no central knowledge of the field, so it also runs with estimated gradients.
- "shared": one virtual gamma-agent (5.8) integrated by the ground station on the flock's
  mean field estimate, followed through the dynamic navigational feedback (5.10); it is kept
  within r of the flock it takes its estimates from (see _step_gamma).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cfswarm.compiled import kernel
from cfswarm.estimation import estimate_field, identity_hessians
from cfswarm.fields import ScalarField
from cfswarm.flocking import PairPotential
from cfswarm.graph import neighbour_pairs
from cfswarm.navigation import GammaAgent, MissionLaw, navigational_feedback
from cfswarm.swarm_state import References, SwarmState

NAVIGATION_MODES = ("per_agent", "shared")
GRADIENT_MODES = ("estimated", "true")
HESSIAN_MODES = ("identity", "estimated", "true")


@dataclass(frozen=True)
class FlockingParams:
    """Gains of (5.3): pair potential, damping c, navigational c1/c2, ranges, and what the navigation may know."""

    potential: PairPotential
    c: float
    c1: float
    c2: float
    comm_range: float
    dimension: int
    gradient: str = "estimated"
    hessian: str = "identity"
    navigation: str = "per_agent"
    max_speed: float = np.inf


@dataclass(frozen=True)
class FilterOutput:
    """What one filter step produced: references, the gradient used (N, 3, of Psi itself) and the alpha pairs."""

    references: References
    gradient: np.ndarray
    pairs: np.ndarray
    adjacency: np.ndarray
    gradient_ok: np.ndarray


class FlockingFilter:
    """The two-layer flocking filter of (5.27) for N agents in m = 2 (planar, at `height`) or 3 dimensions."""

    def __init__(self, params: FlockingParams, law: MissionLaw, field: ScalarField, height: float):
        self.params = params
        self.law = law
        self.field = field
        self.height = height
        self.q: np.ndarray | None = None  # (N, m)
        self.p: np.ndarray | None = None  # (N, m)
        self.gamma: GammaAgent | None = None

    @property
    def dimension(self) -> int:
        return self.params.dimension

    def reset(self, state: SwarmState) -> None:
        """Start the virtual layer where the drones are: q = x, p = v; the gamma-agent at their centroid."""
        m = self.dimension
        self.q = state.positions[:, :m].astype(float).copy()
        self.p = state.velocities[:, :m].astype(float).copy()
        self.p[~state.valid] = 0.0
        centre = self.q[state.valid].mean(axis=0) if state.valid.any() else self.q.mean(axis=0)
        self.gamma = GammaAgent(centre.copy(), np.zeros(m))

    def step(self, dt: float, state: SwarmState) -> FilterOutput:
        """One tick of (5.27) from the measured state (psi filled in); returns the references for every agent."""
        if self.q is None:
            self.reset(state)
        m = self.dimension
        n = state.n_agents
        everyone = bool(state.valid.all())
        index = np.arange(n) if everyone else np.flatnonzero(state.valid)
        x = state.positions[index, :m]
        v = state.velocities[index, :m]
        pot = self.params.potential

        pairs = neighbour_pairs(x, pot.r)
        u, weights = pot.interaction(x, v, pairs)
        u -= self.params.c * v

        sign = self.field.sign
        signed_psi = sign * state.psi[index]
        gradient, hessian, gradient_ok = self._field_knowledge(x, signed_psi)
        if self.params.navigation == "per_agent":
            u += self.law.acceleration(signed_psi, gradient, hessian, v)
        elif index.size > 0:  # the shared gamma-agent needs at least one measurement to move on
            u_r = self._step_gamma(dt, x, signed_psi, gradient, hessian)
            u += navigational_feedback(x, v, self.gamma.position, self.gamma.velocity, self.params.c1, self.params.c2, u_r)

        block = np.zeros((3, n, 3))  # position, velocity, acceleration references in one allocation
        _integrate(self.q, self.p, index, u, dt, self.params.max_speed, block)
        if m == 2:  # planar missions fly at `height` with zero vertical motion
            block[0, :, 2] = self.height
        gradient_full = np.zeros((n, 3))
        gradient_full[index, :m] = sign * gradient
        ok_full = np.zeros(n, dtype=bool)
        ok_full[index] = gradient_ok
        references = References(block[0], block[1], block[2])
        return FilterOutput(references, gradient_full, index[pairs], weights, ok_full)

    def _step_gamma(self, dt: float, x: np.ndarray, signed_psi: np.ndarray, gradient: np.ndarray,
                    hessian: np.ndarray) -> np.ndarray:
        """Advance the shared gamma-agent on what the flock knows of the field; returns u_r (m,).

        With a known Hessian (true or estimated) the flock's mean gradient is carried from its
        centroid to q_r by a first-order Taylor step; with the identity stand-in that step would
        have the wrong scale, so the mean is used as it is. Either way q_r is kept within r of
        the centroid: nobody measures the field farther out, and a gamma-agent that ran ahead of
        a lagging flock would otherwise coast past the source on the flock's gradient.
        """
        k = x.shape[0]
        centroid = np.add.reduce(x) / k
        mean_gradient = np.add.reduce(gradient) / k
        offset = self.gamma.position - centroid
        psi = float(np.add.reduce(signed_psi)) / k
        if self.params.hessian == "identity":
            mean_hessian = hessian[0]
        else:
            mean_hessian = np.add.reduce(hessian) / k
            psi += float(mean_gradient @ offset)
            mean_gradient = mean_gradient + mean_hessian @ offset
        u_r = self.gamma.step(dt, self.law, psi, mean_gradient, mean_hessian, self.params.max_speed)
        lead = self.gamma.position - centroid
        distance = math.sqrt(float(lead @ lead))
        limit = self.params.potential.r
        if distance > limit:
            self.gamma.position = centroid + lead * (limit / distance)
        return u_r

    def _field_knowledge(self, x: np.ndarray, signed_psi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Gradient (K, m), Hessian (K, m, m) of the signed field at the agents, and where they are genuine."""
        m = self.dimension
        k = x.shape[0]
        sign = self.field.sign
        if self.params.gradient == "true":
            gradient = sign * self.field.gradient(self._points3(x))[:, :m]
            gradient_ok = np.ones(k, dtype=bool)
            estimate = None
        else:
            comm_pairs = neighbour_pairs(x, self.params.comm_range)
            estimate = estimate_field(x, signed_psi, comm_pairs, hessian=self.params.hessian == "estimated")
            gradient, gradient_ok = estimate.gradient, estimate.gradient_ok
        if self.params.hessian == "true":
            hessian = sign * self.field.hessian(self._points3(x))[:, :m, :m]
        elif self.params.hessian == "estimated" and estimate is not None:
            hessian = estimate.hessian
        else:
            hessian = identity_hessians(k, m)
        return gradient, hessian, gradient_ok

    def _points3(self, x: np.ndarray) -> np.ndarray:
        """Lift planar positions (K, 2) to 3-D at the flight height for field evaluation."""
        if x.shape[1] == 3:
            return x
        return np.column_stack([x, np.full(x.shape[0], self.height)])


@kernel
def _integrate(q, p, index, u, dt, max_speed, block):
    """Euler step of the virtual layer: p += dt u for the agents in index (speed capped), q += dt p for all.

    Agents without a usable state this tick coast on their last reference velocity. Fills block
    (3, N, 3) with the position, velocity and acceleration references in the first m columns.
    """
    n, m = q.shape
    for row in range(index.size):
        i = index[row]
        squared = 0.0
        for k in range(m):
            new = p[i, k] + dt * u[row, k]
            block[1, i, k] = new
            squared += new * new
        speed = math.sqrt(squared)
        if speed > max_speed:
            factor = min(1.0, max_speed / max(speed, 1e-12))
            for k in range(m):
                block[1, i, k] *= factor
        for k in range(m):
            block[2, i, k] = (block[1, i, k] - p[i, k]) / dt
            p[i, k] = block[1, i, k]
    for i in range(n):
        for k in range(m):
            q[i, k] += dt * p[i, k]
            block[0, i, k] = q[i, k]
            block[1, i, k] = p[i, k]
