"""The formation study's controllers kept as data in firmware_params/lpv/, valid for the exact design files they came from.

The coupled syntheses, on the thesis's modal plant and on the flown one, take about a minute each
(24x24 Lyapunov matrices, a 12-state full-order controller) and the local DT controller (4.23)
several seconds, so missions and tests read the stored vertex matrices; a changed design file
makes them stale. The information flow filter solves in a fraction of a second, but is stored too:
a flight is bit-identical only on the same matrices, and another solver version's filter differs
in its last digits.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from cfswarm.lpv.formation_design import (ABSOLUTE, TRACKING, CoupledSynthesis, FilterSynthesis, FormationDesign,
                                          synthesize_coupled, synthesize_filter)
from cfswarm.lpv.gridded_controller import PolytopicController
from cfswarm.lpv.lmi import SolveReport
from cfswarm.lpv.scheduling import SchedulingRange
from cfswarm.lpv.state_space import StateSpace
from cfswarm.lpv.synthesis_dt import PolytopicSynthesis
from firmware_params import DATA_DIR

COUPLED_CONTROLLER_FILE = DATA_DIR / "lpv" / "coupled_controller.npz"  # the thesis's modal plant (gamma_c reproduced)
FLOWN_COUPLED_CONTROLLER_FILE = DATA_DIR / "lpv" / "coupled_tracking_controller.npz"  # the one the missions fly
LOCAL_CONTROLLER_FILE = DATA_DIR / "lpv" / "local_dt_controller.npz"
FILTER_FILE = DATA_DIR / "lpv" / "information_flow_filter.npz"


def design_digest(design: FormationDesign) -> str:
    """SHA-256 over the formation and unicycle design files' bytes."""
    digest = hashlib.sha256()
    for path in (design.source, design.unicycle.source):
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()


def _store(controller: PolytopicController, report: SolveReport, design: FormationDesign, cache_file: str | Path,
           lambdas: tuple[float, ...]) -> None:
    """Write a polytopic controller's vertex matrices, gamma and certified eigenvalues, stamped with the design's digest."""
    np.savez(
        cache_file,
        A=controller.A, B=controller.B, C=controller.C, D=controller.D,
        scheduling=np.array([controller.scheduling.low, controller.scheduling.high, controller.scheduling.rate_bound]),
        scheduling_name=np.array(controller.scheduling.name),
        sample_time=np.array(controller.sample_time),
        gamma=np.array(controller.gamma),
        lambdas=np.array(lambdas),
        status=np.array(report.status),
        solver=np.array(report.solver),
        design_digest=np.array(design_digest(design)),
    )


def store_coupled(synthesis: CoupledSynthesis, design: FormationDesign, cache_file: str | Path = COUPLED_CONTROLLER_FILE) -> None:
    """Write the coupled controller's vertex matrices, gamma and eigenvalues, stamped with the design's digest."""
    _store(synthesis.controller, synthesis.report, design, cache_file, synthesis.lambdas)


def coupled_cache_file(rotation: str) -> Path:
    """Where the coupled controller of a modal plant's rotation (ABSOLUTE or TRACKING) is kept."""
    return {ABSOLUTE: COUPLED_CONTROLLER_FILE, TRACKING: FLOWN_COUPLED_CONTROLLER_FILE}[rotation]


def cached_digest(cache_file: str | Path = COUPLED_CONTROLLER_FILE) -> str:
    """The digest the cache was stamped with ('' when there is no cache)."""
    cache_file = Path(cache_file)
    if not cache_file.exists():
        return ""
    with np.load(cache_file) as data:
        return str(data["design_digest"])


def load_coupled(design: FormationDesign, cache_file: str | Path | None = None, rotation: str = ABSOLUTE) -> CoupledSynthesis:
    """The cached coupled controller of a rotation if it was built from these design files, otherwise a fresh synthesis, cached.

    cache_file defaults to the rotation's own (coupled_cache_file).
    """
    cache_file = coupled_cache_file(rotation) if cache_file is None else cache_file
    if cached_digest(cache_file) != design_digest(design):
        synthesis = synthesize_coupled(design, rotation=rotation)
        store_coupled(synthesis, design, cache_file)
        return synthesis
    controller, report, lambdas = _load(cache_file)
    return CoupledSynthesis(controller.gamma, controller, lambdas, report, rotation)


def _load(cache_file: str | Path) -> tuple[PolytopicController, SolveReport, tuple[float, ...]]:
    """The controller, solver report and eigenvalues a cache file holds."""
    with np.load(cache_file) as data:
        low, high, rate = (float(v) for v in data["scheduling"])
        controller = PolytopicController(
            A=data["A"], B=data["B"], C=data["C"], D=data["D"],
            scheduling=SchedulingRange(str(data["scheduling_name"]), low, high, rate),
            sample_time=float(data["sample_time"]), gamma=float(data["gamma"]),
        )
        report = SolveReport(str(data["solver"]), str(data["status"]), float(data["gamma"]))
        return controller, report, tuple(float(v) for v in data["lambdas"])


def load_local(design: FormationDesign, cache_file: str | Path = LOCAL_CONTROLLER_FILE) -> PolytopicSynthesis:
    """The local DT controller (4.23) of the separated design and the virtual leader, cached like the coupled one."""
    if cached_digest(cache_file) != design_digest(design):
        from cfswarm.lpv.unicycle_design import synthesize_discrete

        synthesis = synthesize_discrete(design.unicycle)
        _store(synthesis.controller, synthesis.report, design, cache_file, ())
        return synthesis
    controller, report, _ = _load(cache_file)
    return PolytopicSynthesis(controller.gamma, controller, report)


def load_filter(design: FormationDesign, cache_file: str | Path = FILTER_FILE) -> FilterSynthesis:
    """The information flow filter F of the separated design (4.22), cached like the controllers."""
    if cached_digest(cache_file) != design_digest(design):
        synthesis = synthesize_filter(design)
        f = synthesis.filter
        np.savez(cache_file, A=f.A, B=f.B, C=f.C, D=f.D, sample_time=np.array(f.sample_time),
                 gamma=np.array(synthesis.gamma), status=np.array(synthesis.report.status),
                 solver=np.array(synthesis.report.solver), design_digest=np.array(design_digest(design)))
        return synthesis
    with np.load(cache_file) as data:
        f = StateSpace(data["A"], data["B"], data["C"], data["D"], float(data["sample_time"]))
        report = SolveReport(str(data["solver"]), str(data["status"]), float(data["gamma"]))
        return FilterSynthesis(float(data["gamma"]), f, report)
