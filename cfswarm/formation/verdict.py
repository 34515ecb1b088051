"""What a formation flight achieved: Figure 4.9's l2 norm of the formation error, summarised, and the mission's criteria."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.formation.flight import DONE, FOLLOW, FormationTrace
from cfswarm.formation.mission_file import FormationCriteria


def error_norm(trace: FormationTrace) -> np.ndarray:
    """(K,) ||e(k)||_2 over every agent's formation error, the curve of Figure 4.9."""
    return np.linalg.norm(trace.formation_error.reshape(trace.t.size, -1), axis=1)


@dataclass(frozen=True)
class FormationOutcome:
    """The flight's numbers: the error norm while some follower is within an obstacle's reach and over the follow phase,
    its final value, the least follower clearance to an obstacle and the least distance between two followers (m).

    The leader is virtual (it crosses obstacles), so neither its clearance nor its distance to a follower counts."""

    avoiding_s: float
    avoiding_mean: float
    avoiding_peak: float
    follow_mean: float
    follow_peak: float
    final: float
    min_clearance: float
    min_separation: float
    final_place: float  # mean distance of a follower from its place h_i - h_leader beside the leader at the end (m)
    failures: tuple[str, ...]

    @property
    def met(self) -> bool:
        return not self.failures

    def line(self) -> str:
        """The verdict in one line."""
        if self.met:
            return "verdict: met (clearance, separation and final formation error within the mission's criteria)"
        return f"verdict: MISSED: {'; '.join(self.failures)}"


def _mean_peak(values: np.ndarray) -> tuple[float, float]:
    return (float(values.mean()), float(values.max())) if values.size else (float("nan"), float("nan"))


def judge(trace: FormationTrace, criteria: FormationCriteria, offsets: np.ndarray) -> FormationOutcome:
    """The outcome of a trace against the criteria (see FormationCriteria); offsets (N, 2) the formation's h_i."""
    norm = error_norm(trace)
    avoiding = trace.avoiding.any(axis=1)
    follow = trace.phase == FOLLOW
    dt = float(np.median(np.diff(trace.t))) if trace.t.size > 1 else 0.0
    followers = np.ones(trace.position.shape[1], dtype=bool)
    followers[trace.leader] = False
    clearance = float(np.min(trace.clearance[:, followers]))
    bodies = trace.position[:, followers]
    gaps = np.linalg.norm(bodies[:, :, None] - bodies[:, None], axis=-1)
    n = bodies.shape[1]
    gaps[:, np.arange(n), np.arange(n)] = np.inf
    separation = float(gaps.min())
    final = float(norm[-1])
    place = trace.position[-1] - trace.position[-1, trace.leader] - (offsets - offsets[trace.leader])
    failures = []
    if trace.phase[-1] != DONE:
        failures.append(f"the flight ended at t = {trace.t[-1]:.1f} s in phase {trace.phase[-1]}, before its end")
    if clearance < criteria.min_obstacle_clearance_m:
        failures.append(f"a follower came {clearance:.3f} m from an obstacle (criterion {criteria.min_obstacle_clearance_m} m)")
    if separation < criteria.min_separation_m:
        failures.append(f"two followers came {separation:.3f} m close (criterion {criteria.min_separation_m} m)")
    if not final <= criteria.final_formation_error_m:
        failures.append(f"final formation error {final:.3f} m (criterion {criteria.final_formation_error_m} m)")
    return FormationOutcome(float(avoiding.sum() * dt), *_mean_peak(norm[avoiding]), *_mean_peak(norm[follow]), final,
                            clearance, separation, float(np.linalg.norm(place[followers], axis=1).mean()), tuple(failures))


def summary_lines(name: str, design: str, seed: int, outcome: FormationOutcome) -> list[str]:
    """The short summary `cfswarm fly` prints for a formation flight."""
    return [
        f"formation flight {name} ({design} design, seed {seed})",
        f"  formation error ||e||_2: while avoiding obstacles ({outcome.avoiding_s:.0f} s) mean {outcome.avoiding_mean:.3f} m, "
        f"peak {outcome.avoiding_peak:.3f} m; following the leader mean {outcome.follow_mean:.3f} m, "
        f"peak {outcome.follow_peak:.3f} m; final {outcome.final:.3f} m",
        f"  min follower clearance to obstacles {outcome.min_clearance:.3f} m; min distance between followers "
        f"{outcome.min_separation:.3f} m; followers end {outcome.final_place:.3f} m from their places beside the leader",
        f"  {outcome.line()}",
    ]
