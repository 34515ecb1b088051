"""One flocking control tick, shared by the live runner and by replay: filter, then safety.

Given the measured state (psi filled in) and link health, it returns the references to send.
Replay feeds it recorded inputs and must get the recorded references back bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfswarm.fields import ScalarField
from cfswarm.flocking_filter import FilterOutput, FlockingFilter
from cfswarm.lattice_switch import SwitchWatch
from cfswarm.mission import Mission
from cfswarm.safety import SafetySupervisor, SafetyVerdict
from cfswarm.swarm_state import LinkHealth, SwarmState


@dataclass(frozen=True)
class ControlStep:
    """The outcome of one tick: the filter's output, the safety verdict (whose references are sent), and whether
    the mission's lattice switch (cfswarm.lattice_switch) happened at this tick."""

    output: FilterOutput
    verdict: SafetyVerdict
    switched: bool = False


class ControlLoop:
    """Flocking filter + safety supervisor for one mission; arrays over agents throughout."""

    def __init__(self, mission: Mission):
        self.mission = mission
        self.dt = 1.0 / mission.rate_hz
        self.filter = FlockingFilter(mission.flocking, mission.law, mission.field, mission.takeoff_height_m)
        self.safety = SafetySupervisor(mission.safety, mission.arena_min, mission.arena_max, mission.min_agents)
        switch = mission.lattice_switch
        self.switch = SwitchWatch(switch, mission.psi_ref) if switch is not None else None

    def start(self, state: SwarmState) -> None:
        """Begin flocking from the drones' measured state."""
        self.filter.reset(state)

    def warm_up(self, state: SwarmState) -> None:
        """One tick of a throwaway copy with the drones hovering where they stand, before takeoff.

        The first call of the compiled tick loads its machine code from numba's cache (or
        compiles it); done here, that costs the preflight a moment instead of stalling the
        first flocking tick.
        """
        positions = np.nan_to_num(np.array(state.positions, dtype=float))  # a drone without a state stands in at 0
        positions[:, 2] = self.mission.takeoff_height_m
        hover = SwarmState(state.t, positions, np.zeros_like(positions), np.ones(state.n_agents, dtype=bool),
                           self.mission.field.value(positions))
        spare = ControlLoop(self.mission)
        spare.start(hover)
        spare.step(hover, None)

    def step(self, state: SwarmState, health: LinkHealth | None) -> ControlStep:
        """References for this tick from the measured state (with psi) and health."""
        active = self.safety.active_mask(state, health)
        usable = self.safety.usable
        masked = SwarmState(state.t, state.positions, state.velocities, usable, state.psi, state.true_positions, state.age)
        switched = self.switch is not None and self.switch.due(state.t, state.psi, usable)
        if switched:  # on the host, between ticks: the compiled tick only ever sees one lattice
            self.filter.use_potential(self.switch.switch.potential)
        output = self.filter.step(self.dt, masked)
        verdict = self.safety.check(state.t, output.references, state, health, active)
        return ControlStep(output, verdict, switched)


def sense_field(field: ScalarField, state: SwarmState, rng: np.random.Generator) -> np.ndarray:
    """psi (N,) the ground station's field sensor reads at each drone: NaN where the state is not valid.

    Every drone draws its noise, valid or not, so one drone's dropout does not shift the others'.
    """
    if np.count_nonzero(state.valid) == state.valid.size:
        return field.measure(state.positions, rng)
    psi = field.measure(np.where(state.valid[:, None], state.positions, 0.0), rng)
    return np.where(state.valid, psi, np.nan)


def field_sensor_rng(seed: int) -> np.random.Generator:
    """The ground station's own generator for field-measurement noise, independent of the simulator's."""
    return np.random.default_rng(np.random.SeedSequence([seed, 0x5F1E1D]))
