"""The virtual layer (5.27): a flocking filter that integrates its own (q, p) from the drones' measured (x, v).

Each tick: p_dot = -grad V(x) - (L(x) + c I) v + u_gamma(x, v) (5.3)/(5.27), with the
navigational term from the mission's gamma-agent law on the field gradient (true or estimated
from neighbours, Algorithms 2/3). The filter's (q, p, p_dot) are the drones' position, velocity
and acceleration references. Everything is arrays over agents.

Coupling of the two layers:
- "measured" (default): (5.27) as written, the lattice, damping and navigation act on the
  agents' measured (x, v). An agent that lags its reference feeds the lag back into the flock.
- "virtual": they act on the virtual layer's own (q, p), which is then the point-mass flock of
  (5.3); the agents' positions and readings enter only the field estimate, carried from x to q
  by the fit's own second-order Taylor model (Algorithm 2), Psi(q) and g(q) = g(x) + H (q - x),
  and the radio reach. For agents that lag seconds behind their references (AUVs, which turn
  to move sideways): fed back through (5.27), that lag keeps the flock from coming to rest.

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
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from cfswarm.jit import inlined_kernel, kernel
from cfswarm.estimation import FieldEstimate, FitOptions, FitPoints, estimate_into, minimum_neighbours
from cfswarm.fields import ScalarField
from cfswarm.flocking import LatticeGains, PairPotential, interaction_into
from cfswarm.graph import NO_PAIRS, neighbour_pairs, squared_distance
from cfswarm.navigation import (GammaAgent, GammaFollowing, LawGains, MissionLaw, add_accelerations, circulation_frame,
                                follow_gamma_agent)
from cfswarm.peer_radio import PeerRadio
from cfswarm.sim_config import PeerRadioConfig
from cfswarm.swarm_state import References, SwarmState

NAVIGATION_MODES = ("per_agent", "shared")
COUPLING_MODES = ("measured", "virtual")  # what the virtual layer's terms act on: the agents' (x, v) or its own (q, p)
ALIGNMENT_MODES = ("velocity", "reference")  # what (5.3) matches: velocities, or each one relative to its own p_ref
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
    alignment: str = "velocity"  # "reference": level monitoring matches velocities relative to each agent's own p_ref
    coupling: str = "measured"  # "virtual": the layer's terms act on its own (q, p), see the module's docstring


@dataclass(frozen=True)
class FilterOutput:
    """What one filter step produced: references, the gradient used (N, 3, of Psi itself) and the alpha pairs."""

    references: References
    gradient: np.ndarray
    pairs: np.ndarray
    adjacency: np.ndarray
    gradient_ok: np.ndarray


class FilterGains(NamedTuple):
    """The filter's constants for a flight as the compiled tick takes them (FlockingParams, modes as indices).

    r is the alpha range (pairs within it interact) and the shared gamma-agent's leash; height is
    where planar missions fly; sign that of the field the navigation minimises (Remark 5.1).
    """

    estimate: bool
    hessian_mode: int
    per_agent: bool
    relative_alignment: bool  # per agent: (5.3) matches velocities relative to each agent's own p_ref
    virtual: bool  # coupling "virtual": the estimate is carried from the measured x to the virtual q
    gradient_needed: int
    hessian_needed: int
    prior_weight: float
    r: float
    c: float
    c1: float
    c2: float
    max_speed: float
    height: float
    sign: float


class TickArrays(NamedTuple):
    """One tick's arrays: what it starts from and the buffers it writes.

    In: the K agents with a valid state (x, v (K, m) the layer acts on: measured, or the virtual
    (q, p) with coupling "virtual"; where they measured (K, m); signed psi (K,), their agent numbers
    index (K,)), the candidate alpha pairs (P, 2) among them, the points of their gradient fit
    (FitPoints' fields), and the signed field's gradient (K, m) and Hessian (K, m, m), true where
    the mission grants them, else buffers the tick fills. Out: the alpha pairs (P, 2) and their
    a_ij (P,) (the first `count` rows), the position, velocity and acceleration references and
    sign * gradient (4, N, 3), and gradient_ok (N,), by agent.
    """

    x: np.ndarray
    v: np.ndarray
    measured: np.ndarray
    signed_psi: np.ndarray
    index: np.ndarray
    candidates: np.ndarray
    fit_positions: np.ndarray
    fit_psi: np.ndarray
    fit_pairs: np.ndarray
    gradient: np.ndarray
    hessian: np.ndarray
    pairs: np.ndarray
    weights: np.ndarray
    block: np.ndarray
    gradient_ok: np.ndarray


class FilterState(NamedTuple):
    """The virtual layer's (q, p) (N, m) and the agents' own earlier samples (OwnMemory's (S, N, m) and (S, N))."""

    q: np.ndarray
    p: np.ndarray
    memory_positions: np.ndarray
    memory_psi: np.ndarray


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
        self.memory: OwnMemory | None = None  # set by reset, with no samples when memory_s is 0
        self.prior: EstimatePrior | None = None  # set by reset
        self.radio: PeerRadio | None = None
        self.state: FilterState | None = None  # set by reset: q, p and the memory's arrays
        self.law_gains = law.gains
        pot = params.potential
        self.gains = FilterGains(
            params.gradient == "estimated", HESSIAN_MODES.index(params.hessian), params.navigation == "per_agent",
            params.alignment == "reference", params.coupling == "virtual", minimum_neighbours(params.dimension, False),
            minimum_neighbours(params.dimension, True),
            params.prior_weight, pot.r, params.c, params.c1, params.c2, params.max_speed, height, field.sign,
        )
        self._resident: tuple[tuple, ...] = ()  # set by reset: the records that live all flight, as _tick takes them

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
        self.prior = EstimatePrior.zeros(state.n_agents, m)
        self.radio = PeerRadio(params.peer_radio, state.n_agents, m, state.t) if estimate and params.peer_radio else None
        self.state = FilterState(self.q, self.p, self.memory.positions, self.memory.psi)
        self._bind()

    def use_potential(self, potential: PairPotential) -> None:
        """Fly on from the next step with another pair potential (Mission II's switch, cfswarm.lattice_switch):
        the virtual layer (q, p), the agents' memories and estimates carry on."""
        self.params = replace(self.params, potential=potential)
        self.gains = self.gains._replace(r=potential.r)
        if self.state is not None:
            self._bind()

    def _bind(self) -> None:
        """The records that live all flight, as _tick takes them after dt and the tick."""
        resident = (self.state, self.prior, self.gamma, self.gains, self.params.potential.lattice, self.law_gains)
        self._resident = tuple(tuple(record) for record in resident)

    def step(self, dt: float, state: SwarmState) -> FilterOutput:
        """One tick of (5.27) from the measured state (psi filled in); returns the references for every agent."""
        if self.q is None:
            self.reset(state)
        m = self.dimension
        n = state.n_agents
        everyone = np.count_nonzero(state.valid) == n
        rows = slice(None) if everyone else np.flatnonzero(state.valid)
        index = np.arange(n) if everyone else rows
        measured = np.array(state.positions[rows, :m], dtype=float)  # fresh, writable copies: the tick's argument
        params = self.params
        if self.gains.virtual:
            x, v = self.q[rows].copy(), self.p[rows].copy()
        else:  # types stay the same all flight, so it never recompiles
            x, v = measured, np.array(state.velocities[rows, :m], dtype=float)
        pot = params.potential
        sign = self.field.sign
        signed_psi = np.ascontiguousarray(sign * state.psi[rows], dtype=float)
        estimate = self.gains.estimate
        comm_pairs = neighbour_pairs(measured, params.comm_range) if estimate else NO_PAIRS
        candidates = self._candidates(x, measured, comm_pairs)
        gradient, hessian = self._known_field(x)
        fit_x, fit_psi, fit_pairs = measured, signed_psi, comm_pairs
        if self.radio is not None:  # the neighbours' values as their last P2P packets, each agent's own points
            self.radio.tick(state.t, measured, signed_psi, index)
            fit_x, fit_psi, fit_pairs = self.radio.extend(measured, signed_psi, index, params.comm_range)
        # position, velocity, acceleration references and gradient in one allocation: block
        tick = TickArrays(x, v, measured, signed_psi, index, candidates, fit_x, fit_psi, fit_pairs, gradient, hessian,
                          np.empty(candidates.shape, dtype=np.intp), np.empty(candidates.shape[0]),
                          np.zeros((4, n, 3)), np.zeros(n, dtype=bool))
        count = _tick(dt, tuple(tick), *self._resident)
        self.memory.remember(state.t, measured, signed_psi, index)  # after the fit used the older samples
        pairs = tick.pairs[:count]
        block = tick.block
        references = References(block[0], block[1], block[2])
        return FilterOutput(references, block[3], pairs if everyone else index[pairs], tick.weights[:count],
                            tick.gradient_ok)

    def _candidates(self, x: np.ndarray, measured: np.ndarray, comm_pairs: np.ndarray) -> np.ndarray:
        """The candidate alpha pairs (P, 2): within r of each other where the layer acts (x), and, when the agents
        estimate, within radio reach where they are (measured); the tick keeps those within r."""
        pot, params = self.params.potential, self.params
        if not self.gains.estimate:
            return neighbour_pairs(x, pot.r)
        if not self.gains.virtual:  # r inside the communication range: the alpha pairs are among its pairs
            return comm_pairs if params.comm_range >= pot.r else neighbour_pairs(x, pot.r)
        pairs = neighbour_pairs(x, pot.r)
        gaps = measured[pairs[:, 0]] - measured[pairs[:, 1]]
        reached = pairs[np.einsum("ij,ij->i", gaps, gaps) <= params.comm_range**2]
        reached.setflags(write=False)  # read-only like neighbour_pairs': one array type for the compiled tick
        return reached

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


class EstimatePrior(NamedTuple):
    """Each agent's last fitted gradient (N, m) and Hessian (N, m, m), where they were fitted (N,), and where it stood
    (N, m), kept on board for its next fit.

    On a level curve every reading is the same, so a fit of that tick alone sees no slope across
    the curve; an agent that keeps its previous estimate (its gradient carried by its Hessian to
    where it now is) keeps what the data no longer show and lets them correct the rest.
    """

    gradient: np.ndarray
    hessian: np.ndarray
    gradient_ok: np.ndarray
    hessian_ok: np.ndarray
    position: np.ndarray

    @classmethod
    def zeros(cls, n_agents: int, dimension: int) -> EstimatePrior:
        """No estimate yet for any of n_agents agents."""
        return cls(np.zeros((n_agents, dimension)), np.zeros((n_agents, dimension, dimension)),
                   np.zeros(n_agents, dtype=bool), np.zeros(n_agents, dtype=bool), np.zeros((n_agents, dimension)))


@inlined_kernel
def _carried_prior(prior, x, index):
    """The K agents' previous estimates (EstimatePrior) at their present positions x (K, m): g + H (x - x_prev) where
    H was fitted; a FieldEstimate of K rows."""
    k, m = x.shape
    g = np.zeros((k, m))
    h = np.zeros((k, m, m))
    g_ok = np.zeros(k, dtype=np.bool_)
    h_ok = np.zeros(k, dtype=np.bool_)
    for row in range(k):
        i = index[row]
        g_ok[row] = prior.gradient_ok[i]
        h_ok[row] = prior.hessian_ok[i]
        for a in range(m):
            g[row, a] = prior.gradient[i, a]
            for b in range(m):
                h[row, a, b] = prior.hessian[i, a, b]
                if prior.hessian_ok[i]:
                    g[row, a] += prior.hessian[i, a, b] * (x[row, b] - prior.position[i, b])
    return FieldEstimate(g, h, g_ok, h_ok)


@inlined_kernel
def _keep_estimate(fitted, x, index, prior):
    """Store the K agents' fitted estimates (FieldEstimate, the first K rows) and their positions x (K, m) as each
    agent's prior (EstimatePrior, in place) for the next tick."""
    k, m = x.shape
    for row in range(k):
        i = index[row]
        prior.gradient_ok[i] = fitted.gradient_ok[row]
        prior.hessian_ok[i] = fitted.hessian_ok[row]
        for axis in range(m):
            prior.gradient[i, axis] = fitted.gradient[row, axis]
            prior.position[i, axis] = x[row, axis]
            for other in range(m):
                prior.hessian[i, axis, other] = fitted.hessian[row, axis, other]


@inlined_kernel
def with_own_samples(fit, positions, psi, index):
    """The fit's points (FitPoints: the K agents of this tick first, then any other points of the fit), then the
    stored samples positions (S, N, m), psi (S, N) of the K agents in index, each paired with its agent alone."""
    total, m = fit.positions.shape
    held = 0
    for sample in range(psi.shape[0]):
        for row in range(index.size):
            if math.isfinite(psi[sample, index[row]]):
                held += 1
    pairs = fit.pairs
    points = np.empty((total + held, m))
    values = np.empty(total + held)
    out = np.empty((pairs.shape[0] + held, 2), dtype=pairs.dtype)
    points[:total] = fit.positions
    values[:total] = fit.psi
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
    return FitPoints(points, values, out)


@kernel
def _tick(dt, tick, state, prior, gamma, gains, lattice, law):
    """FlockingFilter.step's compiled entry: each record as a plain tuple of its fields, named here again.

    numba's dispatcher types a plain tuple of arrays in C but a named tuple in Python, some
    microseconds per record and call, a tenth of a tick of three agents; see _step for the tick.
    """
    return _step(dt, TickArrays(*tick), FilterState(*state), EstimatePrior(*prior), GammaAgent(*gamma),
                 FilterGains(*gains), LatticeGains(*lattice), LawGains(*law))


@inlined_kernel
def _step(dt, tick, state, prior, gamma, gains, lattice, law):
    """One filter step for the K agents with a valid state (TickArrays), see FlockingFilter.step.

    The field knowledge: the gradient (and with hessian_mode "estimated" the Hessian) fitted over
    the fit's points (the agents first) and the agents' own earlier samples in `state` (S = 0
    without memory, which also makes the fit unweighted) and each agent's previous estimate
    `prior` (weighted by gains.prior_weight, updated in place) when gains.estimate, else the
    true values already in `tick`; the identity stands in for the Hessian with "identity" (and
    with "estimated" when nothing is fitted). Then the alpha pairs: the candidate pairs within r,
    written into tick.pairs, with their a_ij into tick.weights; returns how many. Then the
    alpha-lattice terms over them (5.3) (with gains.relative_alignment, per agent, matching velocities
    relative to each agent's own p_ref: navigation.circulation_frame), the navigation (per agent or
    the shared gamma-agent) and the Euler step into tick.block and tick.gradient_ok.
    """
    x = tick.x
    v = tick.v
    k, m = x.shape
    candidates = tick.candidates
    pairs = tick.pairs
    squared_r = gains.r * gains.r
    count = 0
    for candidate in range(candidates.shape[0]):
        i = candidates[candidate, 0]
        j = candidates[candidate, 1]
        if squared_distance(x, i, j) <= squared_r:
            pairs[count, 0] = i
            pairs[count, 1] = j
            count += 1
    gradient = tick.gradient
    hessian = tick.hessian
    psi = tick.signed_psi  # the readings the law acts on: where the agents measured, or carried to q
    gradient_ok = np.ones(k, dtype=np.bool_)
    if gains.estimate:
        fit = FitPoints(tick.fit_positions, tick.fit_psi, tick.fit_pairs)
        points = with_own_samples(fit, state.memory_positions, state.memory_psi, tick.index)
        total = points.positions.shape[0]
        options = FitOptions(gains.hessian_mode == HESSIAN_ESTIMATED, gains.gradient_needed, gains.hessian_needed,
                             state.memory_psi.shape[0] > 0, gains.prior_weight)
        fitted = FieldEstimate(np.empty((total, m)), np.empty((total, m, m)), np.empty(total, dtype=np.bool_),
                               np.empty(total, dtype=np.bool_))
        if gains.prior_weight > 0.0:
            carried = _carried_prior(prior, x, tick.index)
        else:  # the thesis's fit: no prior rows, nothing carried or kept
            carried = FieldEstimate(np.zeros((0, m)), np.zeros((0, m, m)), np.zeros(0, dtype=np.bool_),
                                    np.zeros(0, dtype=np.bool_))
        estimate_into(points, options, carried, fitted)
        if gains.prior_weight > 0.0:
            _keep_estimate(fitted, x, tick.index, prior)
        gradient[:] = fitted.gradient[:k]
        gradient_ok[:] = fitted.gradient_ok[:k]
        if options.hessian:  # a true Hessian is not overwritten
            hessian[:] = fitted.hessian[:k]
        if gains.virtual:
            psi = _carry_to_virtual(x, tick.measured, hessian, gradient, psi)
    if gains.hessian_mode == HESSIAN_IDENTITY or (gains.hessian_mode == HESSIAN_ESTIMATED and not gains.estimate):
        for i in range(k):
            for row in range(m):
                for col in range(m):
                    hessian[i, row, col] = 1.0 if row == col else 0.0
    u = np.zeros((k, m))
    matched = circulation_frame(law, gradient, v) if gains.per_agent and gains.relative_alignment else v  # (5.3)'s
    interaction_into(x, matched, pairs[:count], lattice, u, tick.weights[:count])
    if gains.per_agent:
        add_accelerations(law, psi, gradient, hessian, v, u)
    elif k > 0:  # the shared gamma-agent needs at least one measurement to move on
        following = GammaFollowing(gains.c1, gains.c2, gains.r, gains.max_speed, gains.hessian_mode != HESSIAN_IDENTITY)
        follow_gamma_agent(dt, law, following, gamma, x, v, psi, gradient, hessian, u)
    _integrate(dt, tick, gradient_ok, u, state, gains)
    return count


@inlined_kernel
def _carry_to_virtual(q, x, hessian, gradient, psi):
    """The K agents' readings psi (K,) and fitted gradients (K, m) at their measured x (K, m) carried to their virtual
    q (K, m) by the fit's own Taylor model (coupling "virtual"): returns psi + g.e + e.H e / 2 with e = q - x, and
    turns the gradients into g + H e in place, with the Hessians (K, m, m) of the fit."""
    k, m = q.shape
    carried = np.empty(k)
    for i in range(k):
        value = psi[i]
        for row in range(m):
            offset = q[i, row] - x[i, row]
            curvature = 0.0
            for col in range(m):
                curvature += hessian[i, row, col] * (q[i, col] - x[i, col])
            value += offset * (gradient[i, row] + 0.5 * curvature)
            gradient[i, row] += curvature
        carried[i] = value
    return carried


@inlined_kernel
def _integrate(dt, tick, gradient_ok, u, state, gains):
    """Euler step of the virtual layer: p += dt (u - c v) for the agents of the tick (speed capped), q += dt p for all.

    Agents without a usable state this tick coast on their last reference velocity. Fills tick.block
    (4, N, 3) with the position, velocity and acceleration references (planar missions at
    gains.height, at rest vertically) and sign * gradient, and tick.gradient_ok with gradient_ok, by agent.
    """
    q = state.q
    p = state.p
    index = tick.index
    v = tick.v
    block = tick.block
    n, m = q.shape
    for row in range(index.size):
        i = index[row]
        tick.gradient_ok[i] = gradient_ok[row]
        for k in range(m):
            block[3, i, k] = gains.sign * tick.gradient[row, k]
        squared = 0.0
        for k in range(m):
            new = p[i, k] + dt * (u[row, k] - gains.c * v[row, k])
            block[1, i, k] = new
            squared += new * new
        speed = math.sqrt(squared)
        if speed > gains.max_speed:
            factor = gains.max_speed / speed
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
            block[0, i, 2] = gains.height
