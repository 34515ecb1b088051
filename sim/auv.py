"""Hippocampus AUVs behind the Transport interface: the thesis's agents of its 3-D missions (Chapter 3, section 5.3).

Each agent is the nonlinear AUV (3.13) whose centre of gravity tracks the flocking filter's
references (q, p, p_dot) (5.27) in 3-D through the cascaded LPV controller of Figure 3.12
(cached in firmware_params/lpv/), with p and p_dot as feed-forward. As for the unicycles, a
streamed q is followed along the filter's own segment q - (T - age) p between setpoints. Launch
and recovery (the runner's takeoff and landing) move the vehicle kinematically along the
commander's plan, level and at rest, as the unicycle's z does, so the point-mass model's modes,
watchdog and faults hold unchanged; an AUV cannot rise straight up under its own thrust.
"""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.auv_cache import load_cascade
from cfswarm.lpv.auv_model import ATTITUDE
from cfswarm.lpv.auv_parameters import load_auv_design
from cfswarm.lpv.auv_tracking import AuvTrackingLoop
from cfswarm.sim_config import SimConfig
from firmware_params import AnchorLayout
from sim.attitude import world_quaternions_from_ned_euler
from sim.point_mass import FALLING, GROUND, HIGH_LEVEL, LANDING, LEVEL_OUT_S, SETPOINT, SHUTDOWN_S, SampledAgentTransport


class AuvTransport(SampledAgentTransport):
    """N LPV-controlled AUVs; positions and velocities reported are their centres of gravity in the world frame."""

    def __init__(self, config: SimConfig, starts: np.ndarray, anchors: AnchorLayout | None, realtime: bool):
        super().__init__(config=config, starts=starts, anchors=anchors, realtime=realtime)
        design = load_auv_design()
        headings = self.rng.uniform(-np.pi, np.pi, self.n_agents)  # (N,) initial yaw, seeded
        inner, outer = load_cascade()
        self.control_dt = design.controller_sample_time_s
        self.tracking = AuvTrackingLoop(inner, outer, design, AuvTrackingLoop.states_at(self.position, headings), self.control_dt)

    def true_attitudes(self) -> np.ndarray:
        """(N, 4) each AUV's attitude, its tracking state's NED Euler angles turned into the world frame."""
        return world_quaternions_from_ned_euler(self.tracking.states[:, ATTITUDE])

    def _run(self, dt: float) -> None:
        """dt in steps of the controller's sample time (the controllers are discretised at it)."""
        for _ in range(max(1, int(round(dt / self.control_dt)))):
            self._physics_step(self.control_dt)

    def _physics_step(self, dt: float) -> None:
        """One controller sample: streamed agents run the LPV cascade, planned ones follow the plan, the rest rest."""
        self._apply_faults()
        age = self.t - self.last_setpoint
        self.mode[(self.mode == SETPOINT) & (age > SHUTDOWN_S)] = FALLING
        planned, planned_vel, _, finished = self.segments.evaluate(self.t)
        planner = (self.mode == HIGH_LEVEL) | (self.mode == LANDING)
        streaming = self.mode == SETPOINT
        level_out = streaming & (age > LEVEL_OUT_S)
        position = self.tracking.positions()
        target = self.reference.position + self.reference.velocity * (age - self.stream_period)[:, None]
        target = np.where(level_out[:, None], position, target)
        target_vel = np.where(level_out[:, None], 0.0, self.reference.velocity)
        target_acc = np.where(level_out[:, None], 0.0, self.reference.acceleration)
        self.tracking.step(target, streaming, target_vel, target_acc)
        carried = planner | (self.mode == GROUND) | (self.mode == FALLING)
        held = np.where(planner[:, None], planned[:, :3], self.position)
        self.tracking.states[carried] = AuvTrackingLoop.states_at(held[carried], self.tracking.states[carried, 5])
        touched_down = (self.mode == LANDING) & finished | (self.mode == FALLING)
        self.position = self.tracking.positions()
        self.position[touched_down, 2] = 0.0
        self.tracking.states[touched_down] = AuvTrackingLoop.states_at(self.position[touched_down], self.tracking.states[touched_down, 5])
        self.velocity = np.where(planner[:, None], planned_vel[:, :3], self.tracking.velocities())
        self.mode[touched_down] = GROUND
        self.velocity[self.mode == GROUND] = 0.0
        self.t += dt
