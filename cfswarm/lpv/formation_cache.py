"""The coupled formation controller kept as data in firmware_params/lpv/, valid for the exact design files it came from.

Its synthesis takes about a minute (24x24 Lyapunov matrices, a 12-state full-order controller), so
missions and tests read the stored vertex matrices; a changed design file makes it stale.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from cfswarm.lpv.formation_design import CoupledSynthesis, FormationDesign, synthesize_coupled
from cfswarm.lpv.gridded_controller import PolytopicController
from cfswarm.lpv.lmi import SolveReport
from cfswarm.lpv.scheduling import SchedulingRange
from firmware_params import DATA_DIR

COUPLED_CONTROLLER_FILE = DATA_DIR / "lpv" / "coupled_controller.npz"


def design_digest(design: FormationDesign) -> str:
    """SHA-256 over the formation and unicycle design files' bytes."""
    digest = hashlib.sha256()
    for path in (design.source, design.unicycle.source):
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()


def store_coupled(synthesis: CoupledSynthesis, design: FormationDesign, cache_file: str | Path = COUPLED_CONTROLLER_FILE) -> None:
    """Write the controller's vertex matrices, gammas and eigenvalues, stamped with the design's digest."""
    controller = synthesis.controller
    np.savez(
        cache_file,
        A=controller.A, B=controller.B, C=controller.C, D=controller.D,
        scheduling=np.array([controller.scheduling.low, controller.scheduling.high, controller.scheduling.rate_bound]),
        scheduling_name=np.array(controller.scheduling.name),
        sample_time=np.array(controller.sample_time),
        gamma=np.array(synthesis.gamma),
        lambdas=np.array(synthesis.lambdas),
        status=np.array(synthesis.report.status),
        solver=np.array(synthesis.report.solver),
        design_digest=np.array(design_digest(design)),
    )


def cached_digest(cache_file: str | Path = COUPLED_CONTROLLER_FILE) -> str:
    """The digest the cache was stamped with ('' when there is no cache)."""
    cache_file = Path(cache_file)
    if not cache_file.exists():
        return ""
    with np.load(cache_file) as data:
        return str(data["design_digest"])


def load_coupled(design: FormationDesign, cache_file: str | Path = COUPLED_CONTROLLER_FILE) -> CoupledSynthesis:
    """The cached coupled controller if it was built from these design files, otherwise a fresh synthesis, cached."""
    if cached_digest(cache_file) != design_digest(design):
        synthesis = synthesize_coupled(design)
        store_coupled(synthesis, design, cache_file)
        return synthesis
    with np.load(cache_file) as data:
        low, high, rate = (float(v) for v in data["scheduling"])
        controller = PolytopicController(
            A=data["A"], B=data["B"], C=data["C"], D=data["D"],
            scheduling=SchedulingRange(str(data["scheduling_name"]), low, high, rate),
            sample_time=float(data["sample_time"]), gamma=float(data["gamma"]),
        )
        report = SolveReport(str(data["solver"]), str(data["status"]), float(data["gamma"]))
        return CoupledSynthesis(float(data["gamma"]), controller, tuple(float(v) for v in data["lambdas"]), report)
