"""LPV dynamic unicycles behind the Transport interface: the thesis's agents of Missions IV and V (section 5.4.1).

Each agent is the nonlinear dynamic unicycle (3.1) whose handle point (3.2) tracks the flocking
filter's references (q, p, p_dot) (5.27) through the gain-scheduled LPV controller synthesised by
Theorem 2.1 (cached in firmware_params/lpv/), with p and p_dot as feed-forward. A streamed q is
the filter's position at the end of its tick, q_prev + T p, so between setpoints the handle point
follows the filter's own segment q - (T - age) p, T the streaming period, instead of a staircase
its feed-forward would fight. The ground station sees the handle point as the agent's
position. A unicycle drives in the plane: its z follows the commander's takeoff and landing plan
kinematically, so the runner's takeoff/land/watchdog contract of the point-mass model (whose
modes, watchdog and faults this class reuses) holds unchanged. The controller samples of a tick
run in one compiled call (sim.unicycle_kernel), the design library's numpy loop to round-off.
"""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.controller_cache import load_controller
from cfswarm.lpv.parameters import load_unicycle_design
from cfswarm.lpv.unicycle_tracking import UnicycleTrackingLoop
from cfswarm.sim_config import SimConfig
from firmware_params import AnchorLayout
from sim.attitude import heading_quaternions
from sim.kernel_records import FixedKernel
from sim.planned_segments import PlannedSegments
from sim.point_mass import LEVEL_OUT_S, SHUTDOWN_S, SampledAgentTransport
from sim.sampled_agents import SampledAgents
from sim.unicycle_kernel import UnicycleLoopConstants, UnicycleLoopState, unicycle_samples


class UnicycleTransport(SampledAgentTransport):
    """N LPV dynamic unicycles; positions and velocities reported are those of the handle points."""

    def __init__(self, config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool):
        super().__init__(config=config, starts=starts, anchors=anchors, realtime=realtime)
        design = load_unicycle_design()
        headings = self.rng.uniform(-np.pi, np.pi, self.n_agents)  # (N,) initial yaw, seeded
        states = UnicycleTrackingLoop.states_with_handle_at(self.position[:, :2], headings, design.constants)
        self.control_dt = design.controller_sample_time_s
        self.tracking = UnicycleTrackingLoop(load_controller(), design.constants, states, self.control_dt)
        self._records = self._kernel_records()
        self._samples = FixedKernel(unicycle_samples)

    def _kernel_records(self) -> tuple[SampledAgents, PlannedSegments, UnicycleLoopState, UnicycleLoopConstants]:
        """The kernel's records over this swarm's arrays, which every step updates in place."""
        tracking, sampled = self.tracking, self.tracking.sampled
        agents, plan = self._agent_records()
        loop = UnicycleLoopState(tracking.states, tracking.controller_states, tracking.inputs, tracking.schedule)
        c = tracking.constants
        constants = UnicycleLoopConstants(
            sampled.grid, sampled.A, sampled.B, sampled.C, sampled.D, c.mass_kg, c.yaw_inertia_kg_m2, c.handle_distance_m,
            tracking.scheduling_range.low, tracking.scheduling_range.high,
            tracking.scheduling_range.filter_gain(self.control_dt), self.control_dt, LEVEL_OUT_S, SHUTDOWN_S,
        )
        return agents, plan, loop, constants

    def true_attitudes(self) -> np.ndarray:
        """(N, 4) each unicycle's heading (its tracking state psi) as a level body's quaternion."""
        return heading_quaternions(self.tracking.states[:, 2])
