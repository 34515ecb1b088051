"""Chapter 4's two formation designs as ready problems: the robust information flow filter (4.21) and the coupled controller (4.24).

Separated: the filter F of the virtual network loop (Figure 4.3), robust for every normalized
Laplacian (eigenvalues in the Perron disc |lambda - 1| <= 1), designed apart from the agents.
Coupled: one DT LPV controller K_C(rho) with inputs [e_f; e_t] and outputs [p; u_t] (Figure 4.4),
designed on the modal subsystem (4.19) by Algorithm 1 (Theorem 4.2): certified at lambda_N, where
the LMIs solve, and checked on the frozen loops of every other eigenvalue (Corollary 4.1 asks for
lambda_2 too; its LMIs stop on numerical errors, README, LPV agents). Two frames for the agent's
rotation: the thesis's (3.11) turns the absolute position (ABSOLUTE, the gamma_c reproduced) and the
flown network's, where it turns the tracking error (TRACKING, README, the formation study).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfswarm.lpv.gridded_controller import PolytopicController
from cfswarm.lpv.lmi import DEFAULT_SOLVER, SolveReport
from cfswarm.lpv.mixed_sensitivity import GeneralizedPlant
from cfswarm.lpv.parameters import FirstOrderWeight, UnicycleDesign, load_unicycle_design
from cfswarm.lpv.formation_graph import FormationGraph
from cfswarm.lpv.state_space import StateSpace, first_order_filter, lower_feedback
from cfswarm.lpv.synthesis_modal import synthesize_vertices
from cfswarm.lpv.unicycle_design import scheduling_range
from cfswarm.lpv.unicycle_model import handle_point_lpv_discrete
from firmware_params import DATA_DIR, ConfigError, is_finite, read_yaml

DEFAULT_FORMATION_FILE = DATA_DIR / "lpv" / "formation.yaml"
PLANE = 2  # m = 2: agents move in the plane, every weight is W I_2
# Where the coupled modal plant's rotation T_s v_t / d of (3.11) acts: on the agent's absolute position, as
# printed, or on its tracking error J p - y, as in a network that only ever measures differences of positions.
ABSOLUTE, TRACKING = "absolute", "tracking"
ROTATIONS = (ABSOLUTE, TRACKING)


@dataclass(frozen=True)
class FormationDesign:
    """Everything chapter 4's syntheses need, from firmware_params/lpv/formation.yaml and the unicycle design."""

    graph: FormationGraph
    thesis_lambda_2: float
    thesis_lambda_max: float
    integrator_pole: float
    iff_thesis_gamma: float
    iff_w_f: FirstOrderWeight
    iff_thesis_filter: FirstOrderWeight
    coupled_thesis_gamma: float
    w_f: FirstOrderWeight
    w_t: FirstOrderWeight
    w_ut: FirstOrderWeight
    j: FirstOrderWeight
    unicycle: UnicycleDesign
    source: str


def _weight(table: object, path: Path, where: str, integrator_allowed: bool) -> FirstOrderWeight:
    """(b0 + b1 z^-1) / (1 + a1 z^-1) from {b0, b1, a1}; a1 = -1 (a pole at z = 1) only where the thesis prints one."""
    if not isinstance(table, dict):
        raise ConfigError(path, where, "expected a table {b0, b1, a1}")
    values = []
    for key in ("b0", "b1", "a1"):
        value = table.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value):
            raise ConfigError(path, f"{where}.{key}", f"must be a finite number, got {value!r}")
        values.append(float(value))
    b0, b1, a1 = values
    if abs(a1) > 1.0 or (abs(a1) == 1.0 and not (integrator_allowed and a1 == -1.0)):
        raise ConfigError(path, f"{where}.a1", f"the pole -a1 must lie inside the unit circle (or be 1 for an integrator), got {a1}")
    return FirstOrderWeight((b0, b1), (1.0, a1), discrete=True)


def _positive(table: dict, key: str, path: Path, where: str) -> float:
    value = table.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not is_finite(value) or value <= 0:
        raise ConfigError(path, f"{where}.{key}" if where else key, f"must be a positive finite number, got {value!r}")
    return float(value)


def _graph(rows: object, path: Path) -> FormationGraph:
    """The graph from one list of neighbours per agent, agents numbered 1..N in order."""
    if not isinstance(rows, list) or not rows:
        raise ConfigError(path, "graph.neighbours", "expected one list of neighbours per agent, agents numbered from 1")
    parsed = []
    for agent, row in enumerate(rows, start=1):
        if not isinstance(row, list) or any(isinstance(j, bool) or not isinstance(j, int) for j in row):
            raise ConfigError(path, f"graph.neighbours[{agent}]", f"expected a list of agent numbers, got {row!r}")
        parsed.append(tuple(j - 1 for j in row))
    try:
        return FormationGraph(tuple(parsed))
    except ValueError as exc:
        raise ConfigError(path, "graph.neighbours", str(exc)) from None


def load_formation_design(path: str | Path | None = None, unicycle_file: str | Path | None = None) -> FormationDesign:
    """Read and check the formation design file (default firmware_params/lpv/formation.yaml) and the unicycle design."""
    path = Path(path) if path is not None else DEFAULT_FORMATION_FILE
    data = read_yaml(path, "formation design file")
    if not isinstance(data, dict):
        raise ConfigError(path, None, "expected tables graph, information_flow_filter, coupled")
    for table in ("graph", "information_flow_filter", "coupled"):
        if not isinstance(data.get(table), dict):
            raise ConfigError(path, table, "missing table")
    graph, iff, coupled = data["graph"], data["information_flow_filter"], data["coupled"]
    pole = _positive(data, "integrator_pole", path, "")
    if pole >= 1.0:
        raise ConfigError(path, "integrator_pole", f"must lie inside the unit circle (below 1), got {pole}")
    return FormationDesign(
        graph=_graph(graph.get("neighbours"), path),
        thesis_lambda_2=_positive(graph, "thesis_lambda_2", path, "graph"),
        thesis_lambda_max=_positive(graph, "thesis_lambda_max", path, "graph"),
        integrator_pole=pole,
        iff_thesis_gamma=_positive(iff, "thesis_gamma", path, "information_flow_filter"),
        iff_w_f=_weight(iff.get("w_f"), path, "information_flow_filter.w_f", True),
        iff_thesis_filter=_weight(iff.get("thesis_filter"), path, "information_flow_filter.thesis_filter", True),
        coupled_thesis_gamma=_positive(coupled, "thesis_gamma", path, "coupled"),
        w_f=_weight(coupled.get("w_f"), path, "coupled.w_f", True),
        w_t=_weight(coupled.get("w_t"), path, "coupled.w_t", True),
        w_ut=_weight(coupled.get("w_ut"), path, "coupled.w_ut", True),
        j=_weight(coupled.get("j"), path, "coupled.j", False),
        unicycle=load_unicycle_design(unicycle_file),
        source=str(path),
    )


def regularised(weight: FirstOrderWeight, integrator_pole: float) -> FirstOrderWeight:
    """The weight with a pole at z = 1 moved to integrator_pole (the file's integrator_pole); others unchanged."""
    if weight.denominator[1] != -1.0:
        return weight
    return FirstOrderWeight(weight.numerator, (1.0, -integrator_pole), discrete=True)


def weight_system(weight: FirstOrderWeight, design: FormationDesign, channels: int = PLANE) -> StateSpace:
    """A weight or the pre-filter J of the design as a DT system, W I_channels at the agents' sample time (J for missions too)."""
    return first_order_filter(regularised(weight, design.integrator_pole), channels, design.unicycle.sample_time_s)


# --- the separated design: the robust information flow filter (Figure 4.3) ---------------------------


@dataclass(frozen=True)
class FilterSynthesis:
    """The information flow filter F (one channel; the filter is F I_2) and its gamma_F."""

    gamma: float
    filter: StateSpace
    report: SolveReport


def filter_design_plant(design: FormationDesign) -> GeneralizedPlant:
    """The robust filter design loop of Figure 4.3 for one channel: F in the virtual network loop, lambda in the Perron disc.

    Each agent's filter output p reaches its neighbours one sample later (an agent cannot use
    their p(k) to compute its own), so e = lambda (r - z^-1 p), p = F e. With lambda = 1 + delta,
    |delta| <= 1 (the disc holding every normalized Laplacian's eigenvalues), the uncertainty sees
    z_delta = r - z^-1 p and returns w, e = z_delta + w; performance is W_f e. State [p(k-1), x_Wf];
    inputs [w, r], control p; outputs [z_delta, W_f e], measurement e.
    """
    w = weight_system(design.iff_w_f, design, channels=1)
    a, b, c, d = (float(m[0, 0]) for m in (w.A, w.B, w.C, w.D))
    return GeneralizedPlant(
        A=np.array([[0.0, 0.0], [-b, a]]),
        B1=np.array([[0.0, 0.0], [b, b]]),
        B2=np.array([[1.0], [0.0]]),
        C1=np.array([[-1.0, 0.0], [-d, c]]),
        C2=np.array([[-1.0, 0.0]]),
        D11=np.array([[0.0, 1.0], [d, d]]),
        D12=np.zeros((2, 1)),
        D21=np.array([[1.0, 1.0]]),
        sample_time=design.unicycle.sample_time_s,
    )


def synthesize_filter(design: FormationDesign, solver: str = DEFAULT_SOLVER) -> FilterSynthesis:
    """The robust information flow filter: least gamma_F of the loop of Figure 4.3 over full-order F (thesis 1.4509)."""
    result = synthesize_vertices([filter_design_plant(design)], solver, "robust information flow filter (Figure 4.3)")
    f = StateSpace(result.A[0], result.B[0], result.C[0], result.D[0], design.unicycle.sample_time_s)
    return FilterSynthesis(result.gamma, f, result.report)


# --- the coupled design: one LPV controller for the modal subsystem (4.19) ---------------------------


@dataclass(frozen=True)
class CoupledSynthesis:
    """The coupled controller K_C(rho): inputs [e_f (2); e_t (2)], outputs [p (2); u_t (2)]; its gamma_c on the modal loop.

    lambdas are the eigenvalues the LMIs certify gamma at (under arbitrary variation of rho); rotation
    the modal plant's frame (ABSOLUTE or TRACKING) it was designed on.
    """

    gamma: float
    controller: PolytopicController
    lambdas: tuple[float, ...]
    report: SolveReport
    rotation: str = ABSOLUTE


# Signal layout of the coupled modal plant: state [x_g (4), x_J (2), x_Wf (2), x_Wt (2), x_Wut (2)],
# exogenous r (2), controls [p (2), u_t (2)], performance [W_f e_f, W_t e_t, W_ut u_t], measurements [e_f, e_t].


def coupled_modal_plant(design: FormationDesign, theta: float, lam: float, rotation: str = ABSOLUTE) -> GeneralizedPlant:
    """The modal subsystem (4.16) of Laplacian eigenvalue lam with the shaping filters (4.24), frozen at theta = v_t.

    The agent (3.11) tracks the pre-filtered virtual reference J p; the measurements are the modal
    formation error e_f = lam (r - J p) and the tracking error e_t = J p - y_g (4.5); performance
    is [W_f e_f; W_t e_t; W_ut u_t] (Figure 4.4). ABSOLUTE turns y_g with the body frame while J p,
    r and the weights stay put, so v_t multiplies the agent's distance from the frame's origin;
    TRACKING turns y_g - J p instead: J p turns with the frame too, as in a network whose body-frame
    errors are differences of positions, and then no absolute position meets v_t.
    """
    if rotation not in ROTATIONS:
        raise ValueError(f"unknown rotation {rotation!r} (known: {', '.join(ROTATIONS)})")
    constants, sample_time = design.unicycle.dt_constants, design.unicycle.sample_time_s
    agent = handle_point_lpv_discrete(theta, constants, sample_time)
    j = weight_system(design.j, design)
    wf, wt, wut = weight_system(design.w_f, design), weight_system(design.w_t, design), weight_system(design.w_ut, design)
    if np.any(j.D != 0.0):
        raise ValueError("the pre-filter J must be strictly proper (4.2)")
    m = PLANE
    n_g = agent.n_states
    blocks = [n_g, m, m, m, m]
    n = sum(blocks)
    g, jj, f, t, ut = (slice(sum(blocks[:k]), sum(blocks[: k + 1])) for k in range(5))
    A = np.zeros((n, n))
    A[g, g] = agent.A
    if rotation == TRACKING:
        turn = agent.A - handle_point_lpv_discrete(0.0, constants, sample_time).A  # (T_s v_t / d) on the position
        A[g, jj] = -turn @ agent.C.T @ j.C
    A[jj, jj] = j.A
    A[f, f] = wf.A
    A[f, jj] = -lam * wf.B @ j.C
    A[t, t] = wt.A
    A[t, jj] = wt.B @ j.C
    A[t, g] = -wt.B @ agent.C
    A[ut, ut] = wut.A
    B1 = np.zeros((n, m))
    B1[f] = lam * wf.B
    B2 = np.zeros((n, 2 * m))
    B2[jj, :m] = j.B
    B2[g, m:] = agent.B
    B2[ut, m:] = wut.B
    C1 = np.zeros((3 * m, n))
    C1[:m, f] = wf.C
    C1[:m, jj] = -lam * wf.D @ j.C
    C1[m : 2 * m, t] = wt.C
    C1[m : 2 * m, jj] = wt.D @ j.C
    C1[m : 2 * m, g] = -wt.D @ agent.C
    C1[2 * m :, ut] = wut.C
    D11 = np.zeros((3 * m, m))
    D11[:m] = lam * wf.D
    D12 = np.zeros((3 * m, 2 * m))
    D12[2 * m :, m:] = wut.D
    C2 = np.zeros((2 * m, n))
    C2[:m, jj] = -lam * j.C
    C2[m:, jj] = j.C
    C2[m:, g] = -agent.C
    D21 = np.vstack([lam * np.eye(m), np.zeros((m, m))])
    return GeneralizedPlant(A, B1, B2, C1, C2, D11, D12, D21, design.unicycle.sample_time_s)


def design_lambdas(design: FormationDesign) -> tuple[float, float]:
    """lambda_2 and lambda_N of the design file's graph (Corollary 4.1)."""
    modes = design.graph.modes()
    return modes.lambda_2(), modes.lambda_max()


def synthesize_coupled(design: FormationDesign, solver: str = DEFAULT_SOLVER, rotation: str = ABSOLUTE) -> CoupledSynthesis:
    """The coupled formation controller by Algorithm 1 on the modal subsystem of lambda_N (thesis gamma_c 2.82).

    lambda_N sets the gain (3.09 alone, against about 0.24 at lambda_2 alone); at lambda_2 the
    LMIs, alone or together with lambda_N, stop on a numerical error in every form tried (README,
    LPV agents), so the synthesis certifies lambda_N under arbitrary variation of rho and the
    other eigenvalues are checked on the closed loops it makes (tests/lpv/test_formation_coupled.py).
    rotation picks the modal plant's frame: ABSOLUTE reproduces gamma_c, TRACKING is the one flown.
    """
    scheduling = scheduling_range(design.unicycle)
    lambdas = (design_lambdas(design)[1],)
    plants = [coupled_modal_plant(design, float(theta), lambdas[0], rotation) for theta in scheduling.vertices()]
    result = synthesize_vertices(plants, solver, f"coupled formation controller (Algorithm 1 at lambda_N, {rotation} rotation)")
    controller = PolytopicController(
        A=result.A, B=result.B, C=result.C, D=result.D, scheduling=scheduling,
        sample_time=design.unicycle.sample_time_s, gamma=result.gamma,
    )
    return CoupledSynthesis(result.gamma, controller, lambdas, result.report, rotation)


def frozen_peak_gain(design: FormationDesign, synthesis: CoupledSynthesis, thetas: int = 5, frequencies: int = 3001) -> float:
    """The largest peak gain of the frozen modal closed loops over every follower eigenvalue of the graph and v_t on a grid.

    A check beside the LMI certificate, which holds at lambda_N, on the modal plant of the synthesis's own
    rotation: raises ValueError if a loop is unstable.
    """
    omega = np.linspace(1e-5, np.pi, frequencies) / design.unicycle.sample_time_s
    worst = 0.0
    for theta in synthesis.controller.scheduling.grid(thetas):
        controller = synthesis.controller.frozen(float(theta))
        for lam in design.graph.modes().eigenvalues[1:]:
            plant = coupled_modal_plant(design, float(theta), float(lam), synthesis.rotation)
            loop = lower_feedback(plant.as_state_space(), controller, plant.n_measurements, plant.n_controls)
            if not loop.is_stable():
                raise ValueError(f"the coupled controller does not stabilise the modal loop at lambda {lam:.4f}, v_t {theta:.2f}")
            worst = max(worst, loop.peak_gain(omega))
    return worst
