"""One control tick as the recorder and the visualization see it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cfswarm.swarm_state import LinkHealth, References, SwarmState


@dataclass(frozen=True)
class Event:
    """Something a pilot should read in the log: a phase change, a safety intervention, a fault."""

    t: float
    level: str  # "info" | "warning" | "error"
    text: str
    agent: int | None = None


@dataclass(frozen=True)
class Tick:
    """Everything known at one tick: measured state, the references sent, and the flocking internals.

    gradient: (N, 3) gradient estimate the navigation used; true_gradient: (N, 3) the field's
    analytic gradient at the measured positions (for comparison); adjacency: (N, N)
    sigma-adjacency a_ij (5.6) of the interaction graph, None where nothing draws it (the
    recorder keeps lambda2 only); lambda2: its algebraic connectivity.
    """

    t: float
    phase: str
    state: SwarmState
    references: References
    gradient: np.ndarray
    true_gradient: np.ndarray
    adjacency: np.ndarray | None
    lambda2: float
    min_separation: float
    health: LinkHealth | None = None
    events: tuple[Event, ...] = field(default_factory=tuple)
