"""One campaign flight, flown in-process on the simulated swarm, as one row of the results table.

The row holds what the flight did (verdict, criteria, separation, abort) and never raises: a flight
that fails becomes a row with its error, so one bad flight does not lose a campaign. Columns whose
names contain `wall` are the only ones that depend on the machine.
"""

from __future__ import annotations

import dataclasses
import math
import time
import traceback
from pathlib import Path
from typing import Any

from cfswarm.campaign.sweep import FlightTask
from cfswarm.verdict import Criterion

CRITERION_PREFIX = "criterion."
WARM_UP_DURATION_S = 2.0  # seconds of flocking the warm-up flight flies: enough to run every compiled kernel


def run_flight(task: FlightTask, records_dir: str | None = None) -> dict[str, Any]:
    """Fly `task` without real time and return its row; optionally record it as records_dir/flight-NNNNNN.arrows."""
    from cfswarm.simulated_flight import fly_simulated

    row = blank_row(task)
    started = time.perf_counter()
    try:
        mission = task.mission()
        if records_dir is not None:  # a flight flown again (--resume) replaces its partial record
            row["record"] = str(Path(records_dir) / f"flight-{task.flight:06d}.arrows")
        result = fly_simulated(mission, row["record"])
    except Exception as exc:  # a failed flight is a row with its error, not a lost campaign
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        row["error"] = f"{type(exc).__name__}: {exc} ({Path(frame.filename).name}:{frame.lineno})"
    else:
        criteria = result.verdict.criteria if result.verdict is not None else ()
        row.update({"met": bool(result.verdict is not None and result.verdict.met), "completed": bool(result.completed),
                    "aborted": not result.completed, "abort_reason": result.abort_reason,
                    "margin": margin(criteria), "min_true_separation_m": float(result.min_true_separation_m),
                    "min_separation_m": float(result.min_separation_m), "flock_time_s": float(result.flock_time_s)})
        row.update({CRITERION_PREFIX + criterion.name: float(criterion.value) for criterion in criteria})
    row["wall_s"] = time.perf_counter() - started
    return row


def blank_row(task: FlightTask) -> dict[str, Any]:
    """The row of a flight that has not flown (yet): its key values, nothing met, nothing measured."""
    return {"flight": task.flight, **dict(task.values), "seed": task.seed, "met": False, "completed": False,
            "aborted": False, "abort_reason": None, "error": None, "margin": math.nan,
            "min_true_separation_m": math.nan, "min_separation_m": math.nan, "flock_time_s": math.nan, "record": None}


def margin(criteria: tuple[Criterion, ...]) -> float:
    """The worst criterion's slack relative to its bound: >= 0 all met, -0.5 the worst missed by half its bound.

    A count met exactly (sources occupied, geofence onsets) has no slack to rank flights by, so a met
    count is left out; a missed one counts. NaN when there is nothing to judge or a value could not be
    measured; the tuner ranks that last.
    """
    slacks = []
    for criterion in criteria:
        bounds = [b for b in (criterion.low, criterion.high) if b is not None]
        if criterion.passed and all(float(v).is_integer() for v in (criterion.value, *bounds)):
            continue
        if criterion.high is not None:
            slacks.append((criterion.high - criterion.value) / (abs(criterion.high) or 1.0))
        if criterion.low is not None:
            slacks.append((criterion.value - criterion.low) / (abs(criterion.low) or 1.0))
    if not all(map(math.isfinite, slacks)) or not criteria:
        return math.nan
    return float(min(slacks)) if slacks else 0.0


def warm_up(task: FlightTask) -> None:
    """Fly a short version of `task` so this process has loaded (or compiled) every numba kernel before real flights."""
    row = run_flight(warm_up_task(task))
    if row["error"] is not None:
        raise RuntimeError(f"the warm-up flight failed: {row['error']}")


def warm_up_task(task: FlightTask) -> FlightTask:
    """`task` flown for WARM_UP_DURATION_S of flocking, its success window and any lattice switch's hold within it."""
    short = (("mission.duration_s", WARM_UP_DURATION_S), ("mission.success.window_s", WARM_UP_DURATION_S / 2))
    if isinstance(task.raw.get("flocking", {}).get("switch"), dict):  # a switch that cannot happen is refused
        short += (("flocking.switch.hold_s", WARM_UP_DURATION_S / 2),)
    return dataclasses.replace(task, flight=-1, values=task.values + short)
