"""The virtual leader's path: a polyline of waypoints flown at constant speed after a hold at its first point."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LeaderPath:
    """Waypoints (K, 2) (m), speed (m/s), and hold_s seconds at the first waypoint while the followers form up."""

    waypoints: np.ndarray
    speed: float
    hold_s: float

    @property
    def length(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)))

    @property
    def end_time(self) -> float:
        """When the path point reaches the last waypoint (s)."""
        return self.hold_s + self.length / self.speed

    def point(self, t: float) -> np.ndarray:
        """(2,) where the path point is at time t: the first waypoint until hold_s, then along the polyline, then the last."""
        legs = np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)
        travelled = min(max(t - self.hold_s, 0.0) * self.speed, float(legs.sum()))
        ends = np.cumsum(legs)
        leg = min(int(np.searchsorted(ends, travelled, side="left")), legs.size - 1)
        start = ends[leg] - legs[leg]
        share = (travelled - start) / legs[leg] if legs[leg] > 0 else 0.0
        return self.waypoints[leg] + share * (self.waypoints[leg + 1] - self.waypoints[leg])
