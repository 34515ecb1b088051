"""Gamma-agent laws for the three scalar-field missions (5.11), (5.16), (5.21) and navigational feedback (5.9)/(5.10).

All laws act on the signed field the swarm minimises (Remark 5.1) and take arrays over
agents: gradients (N, m), Hessians (N, m, m), velocities (N, m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SOURCE_SEEKING = "source_seeking"
LEVEL_TRACKING = "level_tracking"
LEVEL_MONITORING = "level_monitoring"
MISSION_KINDS = (SOURCE_SEEKING, LEVEL_TRACKING, LEVEL_MONITORING)
GRADIENT_FLOOR = 1e-9


def level_rotation(dimension: int) -> np.ndarray:
    """R of (5.21): turns the gradient 90 degrees counter-clockwise in the horizontal plane."""
    rotation = np.zeros((dimension, dimension))
    rotation[0, 1] = -1.0
    rotation[1, 0] = 1.0
    return rotation


@dataclass(frozen=True)
class MissionLaw:
    """One gamma-agent law with its gains: mu, beta, and for level missions psi_ref (signed) and speed alpha."""

    kind: str
    mu: float
    beta: float
    psi_ref: float = 0.0
    speed: float = 0.0

    def reference_velocity(self, gradient: np.ndarray) -> np.ndarray:
        """p_ref = alpha R grad / |grad| (5.21), zero where the gradient vanishes; (N, m)."""
        if self.kind != LEVEL_MONITORING:
            return np.zeros_like(gradient)
        norm = np.linalg.norm(gradient, axis=-1, keepdims=True)
        direction = gradient / np.maximum(norm, GRADIENT_FLOOR)
        return self.speed * direction @ level_rotation(gradient.shape[-1]).T * (norm > GRADIENT_FLOOR)

    def acceleration(self, psi: np.ndarray, gradient: np.ndarray, hessian: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """u_r of the mission's law at states (psi (N,), grad (N, m), H (N, m, m), p (N, m)); (N, m)."""
        damping_hp = np.einsum("nij,nj->ni", hessian, velocity)
        if self.kind == SOURCE_SEEKING:
            return -self.mu * gradient - self.beta * damping_hp  # (5.11)
        error = (psi - self.psi_ref)[:, None]
        if self.kind == LEVEL_TRACKING:
            return -self.mu * error * gradient - self.beta * damping_hp  # (5.16)
        p_ref = self.reference_velocity(gradient)
        return -self.mu * error * gradient - self.beta * (velocity - p_ref) + self._reference_velocity_rate(
            gradient, hessian, velocity
        )  # (5.21)

    def _reference_velocity_rate(self, gradient: np.ndarray, hessian: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """d p_ref / dt = alpha R (I - n n') H p / |grad| along the motion, the feed-forward of (5.21)."""
        norm = np.linalg.norm(gradient, axis=-1, keepdims=True)
        safe = np.maximum(norm, GRADIENT_FLOOR)
        n = gradient / safe
        grad_rate = np.einsum("nij,nj->ni", hessian, velocity)
        normal_part = np.sum(n * grad_rate, axis=-1, keepdims=True) * n
        rate = self.speed * (grad_rate - normal_part) / safe
        return rate @ level_rotation(gradient.shape[-1]).T * (norm > GRADIENT_FLOOR)


def navigational_feedback(
    q: np.ndarray, p: np.ndarray, q_r: np.ndarray, p_r: np.ndarray, c1: float, c2: float, u_r: np.ndarray | None = None
) -> np.ndarray:
    """u_i^gamma = -c1 (q_i - q_r) - c2 (p_i - p_r) (5.9), plus f(q_r, p_r) for a dynamic gamma-agent (5.10)."""
    feedback = -c1 * (q - q_r) - c2 * (p - p_r)
    return feedback if u_r is None else feedback + u_r


@dataclass
class GammaAgent:
    """A shared virtual gamma-agent (5.8): one (q_r, p_r) the whole flock follows, integrated by the ground station."""

    position: np.ndarray  # (m,)
    velocity: np.ndarray  # (m,)

    def step(self, dt: float, law: MissionLaw, psi: float, gradient: np.ndarray, hessian: np.ndarray,
             max_speed: float = np.inf) -> np.ndarray:
        """Advance the gamma-agent one tick (semi-implicit Euler, speed capped like the drones') and return u_r (m,)."""
        u_r = law.acceleration(np.array([psi]), gradient[None], hessian[None], self.velocity[None])[0]
        velocity = self.velocity + dt * u_r
        speed = math.sqrt(float(velocity @ velocity))
        if speed > max_speed:
            velocity *= max_speed / speed
        u_r = (velocity - self.velocity) / dt
        self.velocity = velocity
        self.position = self.position + dt * self.velocity
        return u_r
