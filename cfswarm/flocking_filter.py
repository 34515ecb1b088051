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
  within r of the flock it takes its estimates from (see navigation.follow_gamma_agent).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cfswarm.jit import inlined_kernel, kernel
from cfswarm.estimation import estimate_into, minimum_neighbours
from cfswarm.fields import ScalarField
from cfswarm.flocking import PairPotential, interaction_into
from cfswarm.graph import NO_PAIRS, neighbour_pairs, squared_distance
from cfswarm.navigation import GammaAgent, MissionLaw, add_accelerations, follow_gamma_agent
from cfswarm.peer_radio import PeerRadio, PeerRadioConfig
from cfswarm.swarm_state import References, SwarmState

NAVIGATION_MODES = ("per_agent", "shared")
OWN_SAMPLES = 4  # an agent's own readings kept for its fit, spaced memory_s / OWN_SAMPLES apart
GRADIENT_MODES = ("estimated", "true")
HESSIAN_MODES = ("identity", "estimated", "true")
HESSIAN_IDENTITY = HESSIAN_MODES.index("identity")  # the mode as the compiled tick takes it
HESSIAN_ESTIMATED = HESSIAN_MODES.index("estimated")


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
    memory_s: float = 0.0  # how far back an agent's own measurements join its fit (0: neighbours only)
    prior_weight: float = 0.0  # weight of an agent's previous estimate in its fit (0: none, the thesis's fit)
    peer_radio: PeerRadioConfig | None = None  # None: the fit uses the neighbours' values as the ground station holds them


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
        self._hessian_mode = HESSIAN_MODES.index(params.hessian)
        self._needed = (minimum_neighbours(params.dimension, False), minimum_neighbours(params.dimension, True))
        self.memory: OwnMemory | None = None  # set by reset, with no samples when memory_s is 0
        self.prior: EstimatePrior | None = None  # set by reset
        self.radio: PeerRadio | None = None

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
        params = self.params
        estimate = params.gradient == "estimated"
        own = OWN_SAMPLES if estimate and params.memory_s > 0 else 0  # none: the tick's arguments keep one type
        self.memory = OwnMemory(state.n_agents, m, own, params.memory_s)
        self.prior = EstimatePrior(state.n_agents, m)
        self.radio = PeerRadio(params.peer_radio, state.n_agents, m, state.t) if estimate and params.peer_radio else None

    def step(self, dt: float, state: SwarmState) -> FilterOutput:
        """One tick of (5.27) from the measured state (psi filled in); returns the references for every agent."""
        if self.q is None:
            self.reset(state)
        m = self.dimension
        n = state.n_agents
        everyone = np.count_nonzero(state.valid) == n
        rows = slice(None) if everyone else np.flatnonzero(state.valid)
        index = np.arange(n) if everyone else rows
        x = np.array(state.positions[rows, :m], dtype=float)  # fresh, writable copies: the tick's argument
        v = np.array(state.velocities[rows, :m], dtype=float)  # types stay the same all flight, so it never recompiles
        params = self.params
        pot = params.potential
        sign = self.field.sign
        signed_psi = np.ascontiguousarray(sign * state.psi[rows], dtype=float)
        estimate = params.gradient == "estimated"
        comm_pairs = neighbour_pairs(x, params.comm_range) if estimate else NO_PAIRS
        # the alpha pairs are those within r; when r is inside the communication range they are among its pairs
        candidates = comm_pairs if estimate and params.comm_range >= pot.r else neighbour_pairs(x, pot.r)
        gradient, hessian = self._known_field(x)
        fit_x, fit_psi, fit_pairs = x, signed_psi, comm_pairs
        if self.radio is not None:  # the neighbours' values as their last P2P packets, each agent's own points
            self.radio.tick(state.t, x, signed_psi, index)
            fit_x, fit_psi, fit_pairs = self.radio.extend(x, signed_psi, index, params.comm_range)
        pairs = np.empty(candidates.shape, dtype=np.intp)
        weights = np.empty(candidates.shape[0])
        block = np.zeros((4, n, 3))  # position, velocity, acceleration references and gradient in one allocation
        ok_full = np.zeros(n, dtype=bool)
        count = _tick(
            x, v, signed_psi, fit_x, fit_psi, fit_pairs, self.memory.positions, self.memory.psi, *self.prior.arrays(),
            params.prior_weight, candidates, pot.r * pot.r, pairs, estimate, self._hessian_mode,
            self._needed[0], self._needed[1], gradient, hessian, pot.epsilon, pot.h, pot.a, pot.b, pot.c0, pot.d_sigma,
            pot.r_sigma, weights, params.navigation == "per_agent", *self.law.gains, self.gamma.position,
            self.gamma.velocity, pot.r, params.c1, params.c2, params.c, params.max_speed, self.q, self.p, index, dt,
            self.height, sign, block, ok_full,
        )
        self.memory.remember(state.t, x, signed_psi, index)  # after the fit used the older samples
        pairs = pairs[:count]
        references = References(block[0], block[1], block[2])
        return FilterOutput(references, block[3], pairs if everyone else index[pairs], weights[:count], ok_full)

    def _known_field(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The signed field's true gradient (K, m) and Hessian (K, m, m) where the mission grants them, else buffers for the tick."""
        k, m = x.shape
        sign = self.field.sign
        if self.params.gradient == "true":
            gradient = np.ascontiguousarray(sign * self.field.gradient(self._points3(x))[:, :m])
        else:
            gradient = np.empty((k, m))
        if self.params.hessian == "true":
            hessian = np.ascontiguousarray(sign * self.field.hessian(self._points3(x))[:, :m, :m])
        else:
            hessian = np.empty((k, m, m))
        return gradient, hessian

    def _points3(self, x: np.ndarray) -> np.ndarray:
        """Lift planar positions (K, 2) to 3-D at the flight height for field evaluation."""
        if x.shape[1] == 3:
            return x
        return np.column_stack([x, np.full(x.shape[0], self.height)])


class OwnMemory:
    """Each agent's own earlier measurements (position, signed psi), kept on board, that join its gradient fit.

    A real agent has its own past readings as well as its neighbours' current ones. They make the
    fit of (5.34) local: three agents alone fit one plane between them, the same for all and level
    when they all sit on one level curve; an agent's own track adds the slope along its motion at
    its own position. Samples are spaced memory_s / samples apart; an agent's samples are pairs
    (agent, sample) of the fit only, never neighbours of anyone else.
    """

    def __init__(self, n_agents: int, dimension: int, samples: int, span_s: float):
        self.positions = np.full((samples, n_agents, dimension), np.nan)
        self.psi = np.full((samples, n_agents), np.nan)
        self.spacing_s = span_s / samples if samples else np.inf
        self.next_t = -np.inf if samples else np.inf  # with no samples it never stores one
        self.slot = 0

    def remember(self, t: float, x: np.ndarray, signed_psi: np.ndarray, index: np.ndarray) -> None:
        """Store this tick's measurements of the agents in index once per spacing (after the fit used the older ones)."""
        if t < self.next_t:
            return
        samples = self.psi.shape[0]
        self.next_t = t + self.spacing_s - 1e-9
        self.positions[self.slot] = np.nan
        self.psi[self.slot] = np.nan
        self.positions[self.slot, index] = x
        self.psi[self.slot, index] = signed_psi
        self.slot = (self.slot + 1) % samples


class EstimatePrior:
    """Each agent's last fitted gradient and Hessian and where it stood, kept on board for its next fit.

    On a level curve every reading is the same, so a fit of that tick alone sees no slope across
    the curve; an agent that keeps its previous estimate (its gradient carried by its Hessian to
    where it now is) keeps what the data no longer show and lets them correct the rest.
    """

    def __init__(self, n_agents: int, dimension: int):
        self.gradient = np.zeros((n_agents, dimension))
        self.hessian = np.zeros((n_agents, dimension, dimension))
        self.gradient_ok = np.zeros(n_agents, dtype=bool)
        self.hessian_ok = np.zeros(n_agents, dtype=bool)
        self.position = np.zeros((n_agents, dimension))

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The state as the compiled tick takes and updates it."""
        return self.gradient, self.hessian, self.gradient_ok, self.hessian_ok, self.position


@inlined_kernel
def _carried_prior(gradient, hessian, gradient_ok, hessian_ok, position, x, index):
    """The K agents' previous estimates at their present positions x (K, m): g + H (x - x_prev) where H was fitted."""
    k, m = x.shape
    g = np.zeros((k, m))
    h = np.zeros((k, m, m))
    g_ok = np.zeros(k, dtype=np.bool_)
    h_ok = np.zeros(k, dtype=np.bool_)
    for row in range(k):
        i = index[row]
        g_ok[row] = gradient_ok[i]
        h_ok[row] = hessian_ok[i]
        for a in range(m):
            g[row, a] = gradient[i, a]
            for b in range(m):
                h[row, a, b] = hessian[i, a, b]
                if hessian_ok[i]:
                    g[row, a] += hessian[i, a, b] * (x[row, b] - position[i, b])
    return g, h, g_ok, h_ok


@inlined_kernel
def _keep_estimate(gradient, hessian, gradient_ok, hessian_ok, x, index, kept_gradient, kept_hessian, kept_gradient_ok,
                   kept_hessian_ok, kept_position):
    """Store the K agents' fitted estimates (the first K rows) and their positions as each agent's prior for the next tick."""
    k, m = x.shape
    for row in range(k):
        i = index[row]
        kept_gradient_ok[i] = gradient_ok[row]
        kept_hessian_ok[i] = hessian_ok[row]
        for axis in range(m):
            kept_gradient[i, axis] = gradient[row, axis]
            kept_position[i, axis] = x[row, axis]
            for other in range(m):
                kept_hessian[i, axis, other] = hessian[row, axis, other]


@inlined_kernel
def with_own_samples(x, signed_psi, pairs, positions, psi, index):
    """The fit's points, values and pairs: x, signed_psi and pairs (the K agents of this tick first, then any other
    points of the fit), then the stored samples (S, N) of the K agents in index, each paired with its agent alone."""
    total, m = x.shape
    held = 0
    for sample in range(psi.shape[0]):
        for row in range(index.size):
            if math.isfinite(psi[sample, index[row]]):
                held += 1
    points = np.empty((total + held, m))
    values = np.empty(total + held)
    out = np.empty((pairs.shape[0] + held, 2), dtype=pairs.dtype)
    points[:total] = x
    values[:total] = signed_psi
    out[:pairs.shape[0]] = pairs
    point = total
    pair = pairs.shape[0]
    for sample in range(psi.shape[0]):
        for row in range(index.size):
            agent = index[row]
            if math.isfinite(psi[sample, agent]):
                points[point] = positions[sample, agent]
                values[point] = psi[sample, agent]
                out[pair, 0] = row
                out[pair, 1] = point
                point += 1
                pair += 1
    return points, values, out


@kernel
def _tick(x, v, signed_psi, fit_x, fit_psi, fit_pairs, memory_positions, memory_psi, prior_gradient, prior_hessian,
          prior_gradient_ok, prior_hessian_ok, prior_position, prior_weight, candidates, squared_r, pairs, estimate, hessian_mode, gradient_needed,
          hessian_needed, gradient, hessian, epsilon, h, a, b, c0, d_sigma, r_sigma, weights, per_agent, kind, mu,
          beta, psi_ref, speed, gamma_position, gamma_velocity, leash, c1, c2, c, max_speed, q, p, index, dt, height,
          sign, block, ok_full):
    """One filter step for the K agents with a valid state (x, v (K, m), signed_psi (K,)), see FlockingFilter.step.

    The field knowledge: the gradient (and with hessian_mode "estimated" the Hessian) fitted over
    fit_pairs of the points fit_x with values fit_psi (the agents first) and the agents' own
    earlier samples memory_positions / memory_psi (S, N; S = 0 without memory, which also makes
    the fit unweighted) and each agent's previous estimate prior_* (N, ...; weighted by prior_weight,
    updated in place) when `estimate`, else the true values already in gradient and hessian; the
    identity stands in for the Hessian with "identity" (and with "estimated" when nothing is
    fitted). Then the alpha pairs: the candidate pairs within sqrt(squared_r), written into pairs,
    with their a_ij into weights; returns how many. Then the alpha-lattice terms over them (5.3),
    the navigation (per agent or the shared gamma-agent) and the Euler step into block and ok_full.
    """
    k, m = x.shape
    count = 0
    for candidate in range(candidates.shape[0]):
        i = candidates[candidate, 0]
        j = candidates[candidate, 1]
        if squared_distance(x, i, j) <= squared_r:
            pairs[count, 0] = i
            pairs[count, 1] = j
            count += 1
    gradient_ok = np.ones(k, dtype=np.bool_)
    if estimate:
        points, values, links = with_own_samples(fit_x, fit_psi, fit_pairs, memory_positions, memory_psi, index)
        total = points.shape[0]
        fit_hessian = hessian_mode == HESSIAN_ESTIMATED
        fitted_gradient = np.empty((total, m))
        fitted_hessian = np.empty((total, m, m))
        fitted_ok = np.empty(total, dtype=np.bool_)
        hessian_ok = np.empty(total, dtype=np.bool_)
        if prior_weight > 0.0:
            carried = _carried_prior(prior_gradient, prior_hessian, prior_gradient_ok, prior_hessian_ok,
                                     prior_position, x, index)
        else:  # the thesis's fit: no prior rows, nothing carried or kept
            carried = (np.zeros((0, m)), np.zeros((0, m, m)), np.zeros(0, dtype=np.bool_), np.zeros(0, dtype=np.bool_))
        estimate_into(points, values, links, fit_hessian, gradient_needed, hessian_needed, memory_psi.shape[0] > 0,
                      carried[0], carried[1], carried[2], carried[3], prior_weight, fitted_gradient, fitted_hessian,
                      fitted_ok, hessian_ok)
        if prior_weight > 0.0:
            _keep_estimate(fitted_gradient, fitted_hessian, fitted_ok, hessian_ok, x, index, prior_gradient,
                           prior_hessian, prior_gradient_ok, prior_hessian_ok, prior_position)
        gradient[:] = fitted_gradient[:k]
        gradient_ok[:] = fitted_ok[:k]
        if fit_hessian:  # a true Hessian is not overwritten
            hessian[:] = fitted_hessian[:k]
    if hessian_mode == HESSIAN_IDENTITY or (hessian_mode == HESSIAN_ESTIMATED and not estimate):
        for i in range(k):
            for row in range(m):
                for col in range(m):
                    hessian[i, row, col] = 1.0 if row == col else 0.0
    u = np.zeros((k, m))
    interaction_into(x, v, pairs[:count], epsilon, h, a, b, c0, d_sigma, r_sigma, u, weights[:count])
    if per_agent:
        add_accelerations(kind, mu, beta, psi_ref, speed, signed_psi, gradient, hessian, v, u)
    elif k > 0:  # the shared gamma-agent needs at least one measurement to move on
        follow_gamma_agent(dt, kind, mu, beta, psi_ref, speed, x, v, signed_psi, gradient, hessian,
                           hessian_mode != HESSIAN_IDENTITY, leash, c1, c2, max_speed, gamma_position, gamma_velocity, u)
    _integrate(q, p, index, u, v, c, dt, max_speed, height, gradient, gradient_ok, sign, block, ok_full)
    return count


@inlined_kernel
def _integrate(q, p, index, u, v, c, dt, max_speed, height, gradient, gradient_ok, sign, block, ok_full):
    """Euler step of the virtual layer: p += dt (u - c v) for the agents in index (speed capped), q += dt p for all.

    Agents without a usable state this tick coast on their last reference velocity. Fills block
    (4, N, 3) with the position, velocity and acceleration references (planar missions at
    `height`, at rest vertically) and sign * gradient, and ok_full with gradient_ok, by agent.
    """
    n, m = q.shape
    for row in range(index.size):
        i = index[row]
        ok_full[i] = gradient_ok[row]
        for k in range(m):
            block[3, i, k] = sign * gradient[row, k]
        squared = 0.0
        for k in range(m):
            new = p[i, k] + dt * (u[row, k] - c * v[row, k])
            block[1, i, k] = new
            squared += new * new
        speed = math.sqrt(squared)
        if speed > max_speed:
            factor = max_speed / speed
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
        if m == 2:
            block[0, i, 2] = height
