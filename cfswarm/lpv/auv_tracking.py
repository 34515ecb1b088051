"""N Hippocampus AUVs (3.13) tracking 3-D position references through the cascaded LPV loop of Figure 3.12.

Positions in and out are in the project's world frame (x, y, z up); the vehicles live in NED.
"""

from __future__ import annotations

import numpy as np

from cfswarm.lpv.auv_controller import ScheduledController
from cfswarm.lpv.auv_model import ANGULAR, ATTITUDE, LINEAR, POSITION, WORLD_FROM_NED, auv_derivative, cross, rotation
from cfswarm.lpv.auv_parameters import OUTER_PARAMETERS, AuvDesign

# Below this reference speed (m/s) the path frame keeps its last heading: a resting reference has none;
# below it too the station keeping of `hold_command` acts alone.
HEADING_SPEED_M_S = 0.05
# Station keeping (not the thesis's): the surge loop's natural frequency (rad/s, critically damped), about
# the outer loop's bandwidth of section 3.2.2 (1.02 rad/s), and the distance (m) within which it eases its
# attitude targets to the vehicle's own heading and level, where the direction to the point is noise.
HOLD_FREQUENCY_RAD_S = 0.8
HOLD_RADIUS_M = 0.1
# Nor the thesis's: farther than this from its reference (m) an AUV eases from the LPV loop, a linear design
# about its path, to the station keeping's pursuit (turn to the point, thrust), which it flies alone at twice it.
PURSUIT_DISTANCE_M = 0.5


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def smoothstep(x: np.ndarray) -> np.ndarray:
    """(N,) 0 below 0, 1 above 1, 3 x^2 - 2 x^3 between: a blend with no kink at its ends."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def euler_pitch_yaw(rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N,), (N,) pitch theta and yaw psi of rotation matrices (N, 3, 3) in the convention of R_{phi theta psi}."""
    return -np.arcsin(np.clip(rotations[:, 2, 0], -1.0, 1.0)), np.arctan2(rotations[:, 1, 0], rotations[:, 0, 0])


class AuvTrackingLoop:
    """The physical layer of an AUV swarm: plant states (N, 12) in NED, inner and outer controller states.

    Each step, the outer LPV controller (3.14) acts on the position error in the path frame, the
    frame of the reference's heading chi and climb angle gamma (the orthonormal transformation the
    unicycle loop uses, Figure 3.3, in 3-D), scheduled on the vehicle's attitude relative to that
    frame and its body velocities; it returns surge thrust and pitch and yaw relative to the path.
    Feed-forward adds the thrust that balances surge damping and accelerates along the path, and
    the path's own heading and climb. The inner LPV controller (3.15) turns the attitude error
    (roll reference 0: buoyancy keeps roll, section 3.2) into torques, plus the buoyancy couple of
    the commanded pitch and the cancellation of the Coriolis and Munk moments (3.15) omits (without
    it the vehicle pitched in a +-1.1 rad limit cycle at 1.2 m/s). Both run discretised exactly (zero-order hold) at `sample_time`; the
    nonlinear model (3.13) is integrated by RK4 with the inputs held.

    Added to the thesis's cascade, which it designs for a moving vehicle (its outer grid starts at a
    surge of 0.25 m/s: at rest (3.14) cannot move the vehicle sideways or up): station keeping
    (`hold_command`) for a resting or slow reference or a distant one, blended into the LPV commands
    as the reference speed rises from HEADING_SPEED_M_S to the grid's lowest surge and its distance
    falls to PURSUIT_DISTANCE_M, and the hull's maximum speed of section 3.2 (v_xB max = 1.5 m/s) as a
    cap on the reference speed and on the thrust.
    """

    def __init__(self, inner: ScheduledController, outer: ScheduledController, design: AuvDesign,
                 states: np.ndarray, sample_time: float):
        self.design = design
        self.constants = design.constants
        self.inner = inner.sampled(sample_time)
        self.outer = outer.sampled(sample_time)
        self.sample_time = sample_time
        self.states = np.asarray(states, dtype=float).copy()  # (N, 12) NED
        n = self.states.shape[0]
        self.inner_states = np.zeros((n, self.inner.n_states))
        self.outer_states = np.zeros((n, self.outer.n_states))
        self.inputs = np.zeros((n, 4))  # (N, 4) last [f, tau_phi, tau_theta, tau_psi]
        self.path_heading = self.states[:, 5].copy()  # (N,) chi, kept while the reference rests
        self.hold_heading = self.states[:, 5].copy()  # (N,) the station keeping's heading, kept near its point
        self.pitch_limit = min(abs(inner.grid.low[0]), inner.grid.high[0]) - max(abs(outer.grid.low[0]), outer.grid.high[0])
        self.tracking_speed = float(outer.grid.low[OUTER_PARAMETERS.index("surge_m_s")])  # m/s: the LPV acts alone above it
        self.max_speed = design.max_surge_speed_m_s
        self.max_thrust = -self.constants.damping_kg_per_m[0] * self.max_speed**2  # N: its steady surge is the maximum speed

    @staticmethod
    def states_at(positions: np.ndarray, headings: np.ndarray) -> np.ndarray:
        """(N, 12) AUVs at rest, level, with yaw headings (N,) (rad, NED) at world positions (N, 3)."""
        states = np.zeros((positions.shape[0], 12))
        states[:, POSITION] = positions * WORLD_FROM_NED
        states[:, 5] = headings
        return states

    def positions(self) -> np.ndarray:
        """(N, 3) world positions (z up)."""
        return self.states[:, POSITION] * WORLD_FROM_NED

    def velocities(self) -> np.ndarray:
        """(N, 3) world velocities (z up)."""
        return np.einsum("kij,kj->ki", rotation(self.states[:, ATTITUDE]), self.states[:, LINEAR]) * WORLD_FROM_NED

    def path_frame(self, velocities: np.ndarray) -> np.ndarray:
        """(N, 3, 3) the path frame of reference velocities (N, 3) NED: heading chi, climb gamma within the pitch limit."""
        horizontal = np.hypot(velocities[:, 0], velocities[:, 1])
        moving = np.linalg.norm(velocities, axis=1) > HEADING_SPEED_M_S
        heading = np.where(horizontal > HEADING_SPEED_M_S, np.arctan2(velocities[:, 1], velocities[:, 0]), self.path_heading)
        self.path_heading = heading
        climb = np.where(moving, np.arctan2(-velocities[:, 2], horizontal), 0.0)
        climb = np.clip(climb, -self.pitch_limit, self.pitch_limit)
        return rotation(np.column_stack([np.zeros_like(heading), climb, heading]))

    def hold_command(self, references: np.ndarray, velocities: np.ndarray) -> tuple:
        """Station keeping (not the thesis's): thrust (N,), pitch and yaw references (N,) that turn the vehicle on the
        spot, nose or tail to a reference point (N, 3) NED, and close it by surge thrust along its axis.

        The yaw turns the nearer end to the point's bearing (never more than a quarter turn) and keeps
        that heading within HOLD_RADIUS_M, where the bearing is noise. The pitch points the end the point
        lies ahead of (the sign of the along error, which changes only where the thrust is zero) at it, so
        a vertical error is closed in climbing legs, each ending at the foot of the perpendicular; within
        HOLD_RADIUS_M it eases to level (quadratically, so it rests near level). The thrust is a critically
        damped spring along the body axis on the error and the reference's velocities (N, 3); a point astern
        takes reverse thrust, which assumes Hippocampus's propellers run both ways (the thesis does not say).
        """
        errors = references - self.states[:, POSITION]
        attitude = self.states[:, ATTITUDE]
        axis = rotation(attitude)[:, :, 0]  # (N, 3) body x in NED
        heading = attitude[:, 2]
        ahead = errors[:, 0] * np.cos(heading) + errors[:, 1] * np.sin(heading)  # (N,) horizontal, along the heading
        nearer = np.where(ahead >= 0.0, 1.0, -1.0)
        horizontal = np.hypot(errors[:, 0], errors[:, 1])
        bearing = np.arctan2(nearer * errors[:, 1], nearer * errors[:, 0])
        self.hold_heading = np.where(horizontal > HOLD_RADIUS_M, bearing, self.hold_heading)
        along = np.einsum("ki,ki->k", errors, axis)
        end = np.where(along >= 0.0, 1.0, -1.0)
        climb = np.arctan2(-end * errors[:, 2], np.maximum(end * ahead, 0.0) + HOLD_RADIUS_M)
        pitch = np.minimum(np.linalg.norm(errors, axis=1) / HOLD_RADIUS_M, 1.0) ** 2 * climb
        omega, mass = HOLD_FREQUENCY_RAD_S, self.constants.translational_mass[0]
        closing = np.einsum("ki,ki->k", velocities, axis) - self.states[:, 6]
        return mass * (omega * omega * along + 2.0 * omega * closing), pitch, self.hold_heading

    def outer_command(self, references: np.ndarray, velocities: np.ndarray, accelerations: np.ndarray) -> tuple:
        """Thrust (N,) and attitude references (N, 3) for NED references, velocities, accelerations (N, 3).

        The outer LPV loop (3.14) with feed-forward, blended with `hold_command` by the reference's
        speed (capped at the hull's) and the distance to it (PURSUIT_DISTANCE_M): the LPV's errors are
        weighted by the blend too, so a long hold does not wind up its integral action. The thrust is
        capped by `thrust_cap`.
        """
        speed = np.linalg.norm(velocities, axis=1)
        velocities = velocities * (self.max_speed / np.maximum(speed, self.max_speed))[:, None]
        speed = np.minimum(speed, self.max_speed)
        blend = smoothstep((speed - HEADING_SPEED_M_S) / (self.tracking_speed - HEADING_SPEED_M_S))
        distance = np.linalg.norm(references - self.states[:, POSITION], axis=1)
        blend = blend * (1.0 - smoothstep((distance - PURSUIT_DISTANCE_M) / PURSUIT_DISTANCE_M))
        frame = self.path_frame(velocities)  # (N, 3, 3) path -> NED
        attitude, linear = self.states[:, ATTITUDE], self.states[:, LINEAR]
        errors = np.einsum("kji,kj->ki", frame, references - self.states[:, POSITION])
        relative_pitch, relative_yaw = euler_pitch_yaw(np.einsum("kji,kjl->kil", frame, rotation(attitude)))
        schedule = np.column_stack([relative_pitch, relative_yaw, linear])
        command, self.outer_states = self.outer.step(self.outer_states, blend[:, None] * errors, schedule)
        along = np.einsum("ki,ki->k", velocities, accelerations) / np.maximum(speed, HEADING_SPEED_M_S)
        c = self.constants
        thrust = command[:, 0] + c.translational_mass[0] * along - c.damping_kg_per_m[0] * speed * speed
        relative = np.column_stack([np.zeros_like(thrust), command[:, 1], command[:, 2]])
        pitch, yaw = euler_pitch_yaw(np.einsum("kij,kjl->kil", frame, rotation(relative)))
        hold_thrust, hold_pitch, hold_yaw = self.hold_command(references, velocities)
        cap = self.thrust_cap()
        thrust = np.clip(hold_thrust + blend * (thrust - hold_thrust), -cap, cap)
        pitch = hold_pitch + blend * (pitch - hold_pitch)
        yaw = hold_yaw + blend * wrap(yaw - hold_yaw)
        limit = self.inner.grid.high[0]
        return thrust, np.column_stack([np.zeros_like(pitch), np.clip(pitch, -limit, limit), yaw])

    def thrust_cap(self) -> np.ndarray:
        """(N,) the largest thrust (N) whose steady surge, with the vehicle's sway and heave, is the hull's maximum speed,
        less the surge force the Coriolis terms of (3.13) add in a turn (capped at 10.3 N alone, an AUV reached 1.54 m/s)."""
        linear, angular = self.states[:, LINEAR], self.states[:, ANGULAR]
        momentum = linear * self.constants.translational_mass
        coriolis = -(angular[:, 1] * momentum[:, 2] - angular[:, 2] * momentum[:, 1])
        steady = self.max_thrust * np.maximum(1.0 - (linear[:, 1] ** 2 + linear[:, 2] ** 2) / self.max_speed**2, 0.0)
        return np.maximum(steady - np.maximum(coriolis, 0.0), 0.0)

    def coriolis_moments(self) -> np.ndarray:
        """(N, 3) the moments omega x (J omega) + v x (M v) of (3.13) that (3.15) leaves out, for the inner loop to cancel.

        With Table 3.1's hull they are the Munk moments (m_x - m_z) u w and (m_y - m_x) u v, which turn
        the vehicle away from its path with a gain that grows as u^2.
        """
        c = self.constants
        linear, angular = self.states[:, LINEAR], self.states[:, ANGULAR]
        return cross(angular, angular * c.rotational_inertia) + cross(linear, linear * c.translational_mass)

    def step(self, references: np.ndarray, active: np.ndarray, velocities: np.ndarray | None = None,
             accelerations: np.ndarray | None = None) -> None:
        """Advance every AUV one sample towards world references (N, 3), moving with velocities and accelerations (N, 3) if given.

        Inactive AUVs (N,) get no thrust or torque and their controllers reset.
        """
        velocities = np.zeros_like(references) if velocities is None else velocities
        accelerations = np.zeros_like(references) if accelerations is None else accelerations
        thrust, attitude_reference = self.outer_command(
            references * WORLD_FROM_NED, velocities * WORLD_FROM_NED, accelerations * WORLD_FROM_NED
        )
        attitude = self.states[:, ATTITUDE]
        errors = wrap(attitude_reference - attitude)
        schedule = np.column_stack([attitude[:, 1], np.abs(self.states[:, ANGULAR])])
        torques, self.inner_states = self.inner.step(self.inner_states, errors, schedule)
        torques[:, 1] += self.constants.restoring_moment * np.sin(attitude_reference[:, 1])
        torques += self.coriolis_moments()
        inputs = np.column_stack([thrust, torques])
        inputs[~active] = 0.0
        self.inner_states[~active] = 0.0
        self.outer_states[~active] = 0.0
        self.hold_heading[~active] = self.states[~active, 5]
        self.inputs = inputs
        h = self.sample_time
        k1 = auv_derivative(self.states, inputs, self.constants)
        k2 = auv_derivative(self.states + 0.5 * h * k1, inputs, self.constants)
        k3 = auv_derivative(self.states + 0.5 * h * k2, inputs, self.constants)
        k4 = auv_derivative(self.states + h * k3, inputs, self.constants)
        self.states = self.states + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        self.states[:, 3] = wrap(self.states[:, 3])
        self.states[:, 5] = wrap(self.states[:, 5])
