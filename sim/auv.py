"""Hippocampus AUVs behind the Transport interface: the thesis's agents of its 3-D missions (Chapter 3, section 5.3).

Each agent is the nonlinear AUV (3.13) whose centre of gravity tracks the flocking filter's
references (q, p, p_dot) (5.27) in 3-D through the cascaded LPV controller of Figure 3.12
(cached in firmware_params/lpv/), with p and p_dot as feed-forward. As for the unicycles, a
streamed q is followed along the filter's own segment q - (T - age) p between setpoints. Launch
and recovery (the runner's takeoff and landing) move the vehicle kinematically along the
commander's plan, level and at rest, as the unicycle's z does, so the point-mass model's modes,
watchdog and faults hold unchanged; an AUV cannot rise straight up under its own thrust. The
controller samples of a tick run in one compiled call (sim.auv_kernel), the design library's numpy
loop (cfswarm.lpv.auv_tracking) to round-off.
"""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.auv_cache import load_cascade
from cfswarm.lpv.auv_controller import SampledScheduledController
from cfswarm.lpv.auv_model import ATTITUDE
from cfswarm.lpv.auv_parameters import load_auv_design
from cfswarm.lpv.auv_tracking import HOLD_FREQUENCY_RAD_S, HOLD_RADIUS_M, PURSUIT_DISTANCE_M, AuvTrackingLoop
from cfswarm.sim_config import SimConfig
from firmware_params import AnchorLayout
from sim.attitude import world_quaternions_from_ned_euler
from sim.auv_kernel import MAX_AXES, MIN_AXES, AuvLoopConstants, AuvLoopState, ScheduledMatrices, auv_samples
from sim.kernel_records import FixedKernel
from sim.planned_segments import PlannedSegments
from sim.point_mass import LEVEL_OUT_S, SHUTDOWN_S, SampledAgentTransport
from sim.sampled_agents import SampledAgents


class AuvTransport(SampledAgentTransport):
    """N LPV-controlled AUVs; positions and velocities reported are their centres of gravity in the world frame."""

    def __init__(self, config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool):
        super().__init__(config=config, starts=starts, anchors=anchors, realtime=realtime)
        design = load_auv_design()
        headings = self.rng.uniform(-np.pi, np.pi, self.n_agents)  # (N,) initial yaw, seeded
        inner, outer = load_cascade()
        self.control_dt = design.controller_sample_time_s
        self.tracking = AuvTrackingLoop(inner, outer, design, AuvTrackingLoop.states_at(self.position, headings), self.control_dt)
        self._records = self._kernel_records()
        self._samples = FixedKernel(auv_samples)

    def true_attitudes(self) -> np.ndarray:
        """(N, 4) each AUV's attitude, its tracking state's NED Euler angles turned into the world frame."""
        return world_quaternions_from_ned_euler(self.tracking.states[:, ATTITUDE])

    def _kernel_records(self) -> tuple[SampledAgents, PlannedSegments, AuvLoopState, AuvLoopConstants]:
        """The kernel's records over this swarm's arrays (the tracking loop's among them), which every step updates in place."""
        tracking = self.tracking
        agents, plan = self._agent_records()
        loop = AuvLoopState(tracking.states, tracking.inner_states, tracking.outer_states, tracking.inputs, tracking.path_heading,
                            tracking.hold_heading)
        c = tracking.constants
        constants = AuvLoopConstants(
            scheduled_matrices(tracking.inner), scheduled_matrices(tracking.outer), c.translational_mass,
            c.rotational_inertia, c.damping_kg_per_m, c.angular_damping_kg_m2, c.restoring_moment, tracking.pitch_limit,
            float(tracking.inner.grid.high[0]), self.control_dt, LEVEL_OUT_S, SHUTDOWN_S, tracking.tracking_speed,
            tracking.max_speed, tracking.max_thrust, HOLD_FREQUENCY_RAD_S, HOLD_RADIUS_M, PURSUIT_DISTANCE_M,
        )
        return agents, plan, loop, constants


def scheduled_matrices(controller: SampledScheduledController) -> ScheduledMatrices:
    """The kernel's record of a sampled scheduled controller: its grid, and A (G, n, n), B (G, n, n_e), C (G, n_u, n) in a row."""
    axes = controller.grid.axes
    if not MIN_AXES <= len(axes) <= MAX_AXES:
        names = ", ".join(controller.grid.names)
        raise ValueError(f"the AUV's kernel schedules on {MIN_AXES} to {MAX_AXES} parameters, not {len(axes)} ({names})")
    sizes = np.array([axis.size for axis in axes], dtype=np.int64)
    padded = np.array([np.pad(axis, (0, sizes.max() - axis.size), mode="edge") for axis in axes])
    strides = np.array([int(np.prod(sizes[j + 1:])) for j in range(sizes.size)], dtype=np.int64)
    count = controller.A.shape[0]
    matrices = np.ascontiguousarray(np.concatenate(
        [controller.A.reshape(count, -1), controller.B.reshape(count, -1), controller.C.reshape(count, -1)], axis=1))
    return ScheduledMatrices(padded, sizes, strides, matrices, controller.A.shape[1], controller.B.shape[2],
                             controller.C.shape[1])
