"""Mission II's switch of the alpha-lattice (thesis section 5.3.1): attractive-repulsive while the flock seeks the
level surface, then purely repulsive (d = r) once it is on it, so that the agents spread over the surface.

When: every agent's own reading is within `level_error` of Psi_ref, without a break, for `hold_s`. Each agent
knows its own reading; "all of us" is the AND of those flags over the flock, which a connected flock learns by
flooding a not-yet flag over its links (Algorithm 2 step 1 already sends each reading to the neighbours), at most
one hop a tick. The ground station that runs the filter holds every reading and decides at once: the same switch
without the flood's few ticks of delay. Decided from the measured readings alone, it replays bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.flocking import PairPotential


@dataclass(frozen=True)
class LatticeSwitch:
    """[flocking.switch]: the pair potential flown after the switch, and its condition (level_error, hold_s)."""

    potential: PairPotential
    level_error: float  # field units: each agent's |Psi - Psi_ref| at most this
    hold_s: float  # for this long without a break

    def describe(self) -> str:
        pot = self.potential
        return (f"lattice switched to d = {pot.d:g} m, r = {pot.r:g} m: every agent within {self.level_error:g} of "
                f"Psi_ref for {self.hold_s:g} s")


class SwitchWatch:
    """Watches the flock's readings tick by tick and says on which tick the switch is due (once per flight)."""

    def __init__(self, switch: LatticeSwitch, psi_ref: float):
        self.switch = switch
        self.psi_ref = psi_ref
        self.since: float | None = None  # when every agent was last seen coming onto the surface
        self.done = False

    def due(self, t: float, psi: np.ndarray, usable: np.ndarray) -> bool:
        """Whether the switch happens at this tick: the usable agents' readings psi (N,) all on the surface since hold_s."""
        if self.done:
            return False
        on = bool(usable.any()) and bool(np.all(np.abs(psi[usable] - self.psi_ref) <= self.switch.level_error))
        if not on:
            self.since = None
            return False
        if self.since is None:
            self.since = t
        self.done = t - self.since >= self.switch.hold_s - 1e-9
        return self.done
