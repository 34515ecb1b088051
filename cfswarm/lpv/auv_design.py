"""The AUV's cascaded LPV S/KS designs (Figure 3.12): the attitude loop with (3.16), then the position loop with (3.17).

Each loop is a gridded synthesis over its scheduling vector (section 3.2.1) with one constant pair of
Lyapunov blocks X, Y for every grid point, so the controller holds for any rate of the parameters
and needs none measured (Theorem 2.1 with parameter-independent X and Y). The outer design takes
the attitude as its input directly: the cascade puts the inner loop's bandwidth two decades above
the outer one's (163 against 1.02 rad/s in the thesis), so the outer loop sees it as unity.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import dataclasses
import warnings

import cvxpy as cp
import numpy as np
from scipy.linalg import matrix_balance, null_space

from cfswarm.lpv.auv_controller import ScheduledController
from cfswarm.lpv.auv_model import attitude_lpv, position_lpv
from cfswarm.lpv.auv_parameters import AuvDesign, LoopDesign
from cfswarm.lpv.parameters import FirstOrderWeight
from cfswarm.lpv.errors import LmiInfeasibleError, SolverFailedError
from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport, negative_definite, positive_definite
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant, mixed_sensitivity_plant
from cfswarm.lpv.state_space import StateSpace, first_order_filter, lower_feedback

# Upper bound on X and Y in the controller-construction solve, as a multiple of the largest
# eigenvalue the least-gamma solve found (synthesis_ct bounds them too): without it, maximising
# the coupling margin drives them to infinity.
LYAPUNOV_HEADROOM = 10.0
GAMMA_BACKOFF = 1.05  # the controller is built at 1.05 x the least gamma, for a well-conditioned reconstruction
ADVICE = "no gain-scheduled AUV controller meets these weights; relax W_s or W_ks, or narrow the scheduling ranges"


@dataclass(frozen=True)
class LoopSynthesis:
    """One loop's result: the least gamma, the controller built at the backed-off gamma, the solver reports."""

    gamma: float
    controller: ScheduledController
    optimal_report: SolveReport
    controller_report: SolveReport


@dataclass(frozen=True)
class CascadeSynthesis:
    """The inner (attitude) and outer (position) loops of Figure 3.12."""

    inner: LoopSynthesis
    outer: LoopSynthesis


def solvable_weight(weight: FirstOrderWeight, pole_cap: float) -> FirstOrderWeight:
    """The weight with its pole moved down to pole_cap if above it, unchanged below the cap.

    gain (s + zero)/(s + pole) = (gain/pole)(s + zero) for |s| << pole, so a cap keeping gain/pole
    keeps the weight where the loop lives; (3.16)-(3.17) put W_ks's pole at 1e7 rad/s, a spread
    from the 0.3 rad/s of W_s that the conic solver cannot hold, and the part above the cap lies
    beyond the sampled controller's Nyquist frequency anyway.
    """
    gain, numerator = weight.numerator
    pole = weight.denominator[1]
    if pole <= pole_cap:
        return weight
    scale = pole_cap / pole
    return FirstOrderWeight((gain * scale, numerator * scale), (1.0, pole_cap), discrete=False)


def loop_plant(agent: StateSpace, loop: LoopDesign) -> GeneralizedPlant:
    """The S/KS generalized plant (Figures 3.13, 3.14) of one frozen subsystem with its loop's weights, poles capped."""
    n_y, n_u = agent.C.shape[0], agent.B.shape[1]
    w_s = first_order_filter(solvable_weight(loop.w_s, loop.pole_cap_rad_s), n_y)
    return mixed_sensitivity_plant(agent, w_s, first_order_filter(solvable_weight(loop.w_ks, loop.pole_cap_rad_s), n_u))


def inner_plant(design: AuvDesign, rho: np.ndarray) -> GeneralizedPlant:
    """The inner loop's generalized plant at rho_in: G_in (3.15) with the weights (3.16)."""
    return loop_plant(attitude_lpv(rho, design.constants), design.inner)


def with_attitude_lag(agent: StateSpace, bandwidth: float) -> StateSpace:
    """G_out with its pitch and yaw inputs through the inner closed loop, modelled as bandwidth/(s + bandwidth).

    State [q, v, theta, psi]: the parameter-dependent input columns of (3.14) move into A and the
    controls enter through a constant B2, which one constant pair X, Y needs (with B2 varying over
    the grid, the projections of the LMIs on ker B2^T conflict); the lag is the inner design the
    outer one is based on (section 3.2.2), at the thesis's inner bandwidth.
    """
    n, n_u = agent.n_states, agent.B.shape[1]
    A = np.block([[agent.A, agent.B[:, 1:]], [np.zeros((n_u - 1, n)), -bandwidth * np.eye(n_u - 1)]])
    B = np.block([[agent.B[:, :1], np.zeros((n, n_u - 1))], [np.zeros((n_u - 1, 1)), bandwidth * np.eye(n_u - 1)]])
    C = np.hstack([agent.C, np.zeros((agent.C.shape[0], n_u - 1))])
    return StateSpace(A, B, C, np.zeros((C.shape[0], n_u)))


def outer_plant(design: AuvDesign, rho: np.ndarray) -> GeneralizedPlant:
    """The outer loop's generalized plant at rho_out: G_out (3.14) behind the inner loop, with the weights (3.17)."""
    agent = with_attitude_lag(position_lpv(rho, design.constants), design.inner.thesis_bandwidth_rad_s)
    return loop_plant(agent, design.outer)


def _bounded_real(plant: GeneralizedPlant, X, Y, variables: tuple, gamma) -> cp.Constraint:
    """The bounded-real LMI of the closed loop in linearising variables (K_A, B_hat, C_hat), D_K = 0, constant X, Y."""
    K_A, B_hat, C_hat = variables
    A, B1, B2, C1, C2 = plant.A, plant.B1, plant.B2, plant.C1, plant.C2
    D11, D12, D21 = plant.D11, plant.D12, plant.D21
    n_r, n_z = B1.shape[1], C1.shape[0]
    AX = A @ X + B2 @ C_hat
    YA = Y @ A + B_hat @ C2
    return negative_definite(
        cp.bmat(
            [
                [AX + AX.T, K_A.T + A, B1, (C1 @ X + D12 @ C_hat).T],
                [K_A + A.T, YA + YA.T, Y @ B1 + B_hat @ D21, C1.T],
                [B1.T, (Y @ B1 + B_hat @ D21).T, -gamma * np.eye(n_r), D11.T],
                [C1 @ X + D12 @ C_hat, C1, D11, -gamma * np.eye(n_z)],
            ]
        )
    )


def _projected(plant: GeneralizedPlant, X: cp.Variable, Y: cp.Variable, gamma) -> list[cp.Constraint]:
    """The two LMIs in X and Y alone that the bounded-real LMI's controller variables leave (the elimination lemma).

    N_X spans ker [B2^T D12^T], N_Y spans ker [C2 D21]; a controller at this plant exists for the
    given X, Y and gamma if and only if both projections are negative definite.
    """
    A, B1, B2, C1, C2 = plant.A, plant.B1, plant.B2, plant.C1, plant.C2
    D11, D12, D21 = plant.D11, plant.D12, plant.D21
    n, n_r, n_z = plant.n_states, B1.shape[1], C1.shape[0]
    N_X = null_space(np.hstack([B2.T, D12.T]))
    N_Y = null_space(np.hstack([C2, D21]))
    outer_x = np.block([[N_X, np.zeros((n + n_z, n_r))], [np.zeros((n_r, N_X.shape[1])), np.eye(n_r)]])
    outer_y = np.block([[N_Y, np.zeros((n + n_r, n_z))], [np.zeros((n_z, N_Y.shape[1])), np.eye(n_z)]])
    AX = A @ X
    x_block = cp.bmat([[AX + AX.T, X @ C1.T, B1], [C1 @ X, -gamma * np.eye(n_z), D11], [B1.T, D11.T, -gamma * np.eye(n_r)]])
    YA = Y @ A
    y_block = cp.bmat([[YA + YA.T, Y @ B1, C1.T], [B1.T @ Y, -gamma * np.eye(n_r), D11.T], [C1, D11, -gamma * np.eye(n_z)]])
    return [negative_definite(outer_x.T @ x_block @ outer_x), negative_definite(outer_y.T @ y_block @ outer_y)]


def _solve(problem: cp.Problem, name: str, solver: str) -> SolveReport:
    """lmi.solve's verdicts for the AUV's LMIs; a CLARABEL numerical failure is retried with its equilibration off.

    Equilibration rescales the outer grid's LMIs, which differ only in A's surge-dependent entries,
    into a first iterate CLARABEL cannot factor (NumericalError at iteration 1); unequilibrated
    they solve, while the inner loop's LMIs need it on.
    """
    attempts = [{}, {"equilibrate_enable": False}] if solver == "CLARABEL" else [{}]
    for options in attempts:
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
                problem.solve(solver=solver, **options)
        except cp.error.SolverError as exc:
            failure = f"solver error: {exc}"
            continue
        status = str(problem.status)
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
            raise LmiInfeasibleError(name, status, ADVICE)
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            raise SolverFailedError(name, status)
        return SolveReport(solver=solver, status=status, value=None if problem.value is None else float(problem.value))
    raise SolverFailedError(name, failure)


def balanced(plants: list[GeneralizedPlant]) -> list[GeneralizedPlant]:
    """The plants in state coordinates scaled by one diagonal T for all of them, balancing their summed magnitudes.

    The controller's transfer function does not depend on the plant's state coordinates, so the
    scaling only conditions the LMIs: Table 3.1's inertias (1e-2 kg m^2) against the weights'
    poles (1e4 rad/s) otherwise spread X and Y over nine decades.
    """
    first = plants[0].as_state_space()
    n, n_in, n_out = first.n_states, first.B.shape[1], first.C.shape[0]
    size = n + max(n_in, n_out)
    magnitude = np.zeros((size, size))
    for plant in plants:
        system = plant.as_state_space()
        magnitude[:n, :n] += np.abs(system.A)
        magnitude[:n, n:n + n_in] += np.abs(system.B)
        magnitude[n:n + n_out, :n] += np.abs(system.C)
    _, (scaling, _) = matrix_balance(magnitude, permute=False, separate=True)
    t = scaling[:n]
    return [
        dataclasses.replace(plant, A=plant.A * t[None, :] / t[:, None], B1=plant.B1 / t[:, None], B2=plant.B2 / t[:, None],
                            C1=plant.C1 * t[None, :], C2=plant.C2 * t[None, :])
        for plant in plants
    ]


def synthesize_loop(
    plant_at: Callable[[np.ndarray], GeneralizedPlant], loop: LoopDesign, solver: str = DEFAULT_SOLVER
) -> LoopSynthesis:
    """Minimise the induced L2 gain of F_l(P(rho), K(rho)) over the loop's grid (Theorem 2.1, constant X and Y).

    The grid points share only X and Y, so the controller variables are eliminated and the design
    is three steps: the least gamma over X, Y; at GAMMA_BACKOFF x gamma the largest margin s with
    [X s I; s I Y] >= 0 (X, Y bounded), so I - Y X is far from singular, as in
    synthesis_ct; then, with X and Y fixed, each grid point's controller from its own small LMI.
    """
    plants = balanced([plant_at(rho) for rho in loop.grid.points()])
    n = plants[0].n_states
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, n), symmetric=True)
    coupled = positive_definite(cp.bmat([[X, np.eye(n)], [np.eye(n), Y]]))

    def constraints(gamma) -> list[cp.Constraint]:
        return [coupled] + [c for plant in plants for c in _projected(plant, X, Y, gamma)]

    gamma = cp.Variable(nonneg=True)
    optimal = _solve(cp.Problem(cp.Minimize(gamma), constraints(gamma)), "AUV loop synthesis", solver)
    gamma_opt = float(gamma.value)
    target = GAMMA_BACKOFF * gamma_opt
    bound = LYAPUNOV_HEADROOM * max(np.linalg.eigvalsh(X.value)[-1], np.linalg.eigvalsh(Y.value)[-1])
    scale = cp.Variable(nonneg=True)
    margin = [cp.bmat([[X, scale * np.eye(n)], [scale * np.eye(n), Y]]) >> 0, scale >= 1.0,
              X << bound * np.eye(n), Y << bound * np.eye(n)]
    refined = _solve(cp.Problem(cp.Maximize(scale), constraints(target) + margin), "AUV controller construction", solver)
    X_value, Y_value = 0.5 * (X.value + X.value.T), 0.5 * (Y.value + Y.value.T)
    return LoopSynthesis(gamma_opt, _controller(plants, X_value, Y_value, loop, solver), optimal, refined)


def _controller(plants, X: np.ndarray, Y: np.ndarray, loop: LoopDesign, solver: str) -> ScheduledController:
    """Each grid point's controller for the fixed X, Y: its linearising variables from the bounded-real LMI at the
    least gamma that point allows, then the change of variables inverted with the factors M = I, N = I - Y X.

    The controller keeps the largest of those gammas: the bound it is certified for.
    """
    n = X.shape[0]
    N_inv = np.linalg.inv(np.eye(n) - Y @ X)
    A_list, B_list, C_list, gammas = [], [], [], []
    for plant in plants:
        K_A, B_hat, C_hat = cp.Variable((n, n)), cp.Variable((n, plant.n_measurements)), cp.Variable((plant.n_controls, n))
        point_gamma = cp.Variable(nonneg=True)
        lmi = _bounded_real(plant, X, Y, (K_A, B_hat, C_hat), point_gamma)
        _solve(cp.Problem(cp.Minimize(point_gamma), [lmi]), "AUV controller at a grid point", solver)
        gammas.append(float(point_gamma.value))
        core = K_A.value - Y @ plant.A @ X - B_hat.value @ plant.C2 @ X - Y @ plant.B2 @ C_hat.value
        A_list.append(N_inv @ core)
        B_list.append(N_inv @ B_hat.value)
        C_list.append(C_hat.value)
    return ScheduledController(loop.grid, np.array(A_list), np.array(B_list), np.array(C_list), max(gammas))


def synthesize_cascade(design: AuvDesign, solver: str = DEFAULT_SOLVER) -> CascadeSynthesis:
    """The inner then the outer LPV S/KS design of section 3.2.2 (thesis gamma_in 4.133, gamma_out 2.6031)."""
    inner = synthesize_loop(lambda rho: inner_plant(design, rho), design.inner, solver)
    outer = synthesize_loop(lambda rho: outer_plant(design, rho), design.outer, solver)
    return CascadeSynthesis(inner, outer)


def frozen_closed_loops(
    plant_at: Callable[[np.ndarray], GeneralizedPlant], controller: ScheduledController, rhos: np.ndarray
) -> list[StateSpace]:
    """F_l(P(rho), K(rho)) at each parameter vector of rhos (K, k): the frozen loops a test checks for stability."""
    loops = []
    for rho in rhos:
        plant = plant_at(rho)
        loops.append(lower_feedback(plant.as_state_space(), controller.frozen(rho), plant.n_measurements, plant.n_controls))
    return loops
