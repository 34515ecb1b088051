"""The firmware's high-level commander (crtp_commander_high_level.c) over drones: takeoff, land, go_to, stop.

Planner states per drone: IDLE (motors off: it injects null setpoints), FLYING, LANDING (follows
the path, then IDLE) and DISABLED (the firmware's state after an invalid trajectory evaluation,
which the planner here never produces). A low-level setpoint that the commander accepts stops the
planner (IDLE, firmware >= 2023.07, commander.c), so a later takeoff is accepted; its setpoints
reach the controller once the low-level one's priority is relaxed (notify-setpoint-stop). It runs
at 100 Hz and injects at priority HIGHLEVEL only while the supervisor says the drone can fly.
Commands return the firmware's codes: 0 ok, 1 wrong state, 16 EBUSY while the supervisor blocks it.
"""

from __future__ import annotations

import numpy as np

from sim.control_stack import setpoint as sp
from sim.control_stack.commander import PRIORITY_HIGHLEVEL
from sim.control_stack.planner import PiecewiseTrajectory, Segments

IDLE = 0
FLYING = 1
LANDING = 3
DISABLED = 4

OK = 0
WRONG_STATE = 1
EBUSY = 16


class HighLevelCommander:
    """Planner state (N,) and one trajectory segment per drone; commands take the drone's current estimate."""

    def __init__(self, n: int, starts: np.ndarray):
        self.state = np.full(n, IDLE, dtype=np.int64)
        self.segments = Segments(n, starts)
        self.has_trajectory = np.zeros(n, dtype=bool)
        self.finished = np.ones(n, dtype=bool)  # (N,) trajectory finished (true at boot, without one)
        self._null_modes, self._null_values = sp.null_setpoints(n)
        self._one = np.zeros(n, dtype=bool)
        self.uploaded: dict[int, PiecewiseTrajectory] = {}  # drones flying a trajectory from the trajectory memory

    def _mask(self, i: int) -> np.ndarray:
        mask = self._one.copy()
        mask[i] = True
        return mask

    def _plan(self, i: int, t: float, start: np.ndarray, start_vel: np.ndarray, start_acc: np.ndarray,
              goal: np.ndarray, duration: float, linear: bool) -> None:
        n = self.state.shape[0]
        rows = [np.broadcast_to(np.asarray(a, dtype=float), (4,)) for a in (start, start_vel, start_acc, goal)]
        full = [np.zeros((n, 4)) for _ in rows]
        for array, row in zip(full, rows):
            array[i] = row
        self.segments.plan(self._mask(i), t, *full, duration=max(float(duration), 1e-3), linear=linear)
        self.uploaded.pop(i, None)
        self.has_trajectory[i] = True
        self.finished[i] = False

    def current_goal(self, i: int, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Drone i's planned (x, y, z, yaw), velocity and acceleration (each (4,)) at time t."""
        if i in self.uploaded:
            return self.uploaded[i].evaluate(t)[:3]
        position, velocity, acceleration, _ = self.segments.evaluate(t)
        return position[i], velocity[i], acceleration[i]

    def start_trajectory(self, i: int, t: float, blocked: bool, est_pos: np.ndarray, est_yaw: float,
                         trajectory: PiecewiseTrajectory, relative_position: bool, relative_yaw: bool) -> int:
        """Fly an uploaded trajectory from any state (plan_start_trajectory), relative to the current setpoint
        (FLYING/LANDING) or the estimate if asked: the start shifted there, the yaw turned the short way to it."""
        if blocked:
            return EBUSY
        if self.state[i] in (FLYING, LANDING):
            here = self.current_goal(i, t)[0]
        else:
            here = np.array([*est_pos, est_yaw])
        if relative_position:
            begin = trajectory.start_point()
            trajectory.shift = here[:3] - begin[:3]
            if relative_yaw:
                trajectory.rotation = float((here[3] - begin[3] + np.pi) % (2.0 * np.pi) - np.pi)
        self.uploaded[i] = trajectory
        self.has_trajectory[i] = True
        self.finished[i] = False
        self.state[i] = FLYING
        return OK

    def takeoff(self, i: int, t: float, blocked: bool, est_pos: np.ndarray, est_yaw: float,
                height: float, yaw: float, use_current_yaw: bool, duration: float) -> int:
        """Plan a smooth rise from the estimate (3,) to `height` (absolute, m); only from IDLE."""
        if blocked:
            return EBUSY
        if self.state[i] != IDLE:
            return WRONG_STATE
        self._plan_vertical(i, t, est_pos, est_yaw, height, yaw, use_current_yaw, duration)
        self.state[i] = FLYING
        return OK

    def land(self, i: int, t: float, blocked: bool, est_pos: np.ndarray, est_yaw: float,
             height: float, yaw: float, use_current_yaw: bool, duration: float) -> int:
        """Plan a smooth descent from the estimate (3,) to `height`; when it ends the motors stop. Not while LANDING."""
        if blocked:
            return EBUSY
        if self.state[i] == LANDING:
            return WRONG_STATE
        self._plan_vertical(i, t, est_pos, est_yaw, height, yaw, use_current_yaw, duration)
        self.state[i] = LANDING
        return OK

    def _plan_vertical(self, i: int, t: float, est_pos: np.ndarray, est_yaw: float, height: float, yaw: float,
                       use_current_yaw: bool, duration: float) -> None:
        """Rest-to-rest segment from the estimate straight up or down to `height`, as takeoff and land plan it."""
        target_yaw = est_yaw if use_current_yaw else yaw
        start = np.array([*est_pos, est_yaw])
        self._plan(i, t, start, 0.0, 0.0, np.array([est_pos[0], est_pos[1], height, target_yaw]), duration, False)

    def go_to(self, i: int, t: float, blocked: bool, est_pos: np.ndarray, est_yaw: float,
              goal: np.ndarray, yaw: float, duration: float, relative: bool, linear: bool) -> int:
        """Plan to goal (3,) and yaw (rad) from the current setpoint (FLYING/LANDING) or the estimate (IDLE/DISABLED)."""
        if blocked:
            return EBUSY
        if self.state[i] in (FLYING, LANDING):
            start, start_vel, start_acc = self.current_goal(i, t)
        else:
            start, start_vel, start_acc = np.array([*est_pos, est_yaw]), np.zeros(4), np.zeros(4)
        target = np.array([*goal, yaw], dtype=float)
        if relative:
            target = target + start
        self._plan(i, t, start, start_vel, start_acc, target, duration, linear)
        self.state[i] = FLYING
        return OK

    def stop(self, i: int, blocked: bool) -> int:
        """Stop: planner IDLE, which means null setpoints and motors off."""
        if blocked:
            return EBUSY
        self.state[i] = IDLE
        return OK

    def preempt(self, mask: np.ndarray) -> None:
        """A low-level setpoint took over these drones: the planner stops (crtpCommanderHighLevelStop), forgetting its path."""
        self.state[mask] = IDLE

    def setpoints(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(inject mask (N,), modes (N,7), values (N,21)) for this 100 Hz step.

        FLYING and LANDING drones get the segment's position, velocity, acceleration and yaw; IDLE
        drones get the null setpoint; DISABLED drones get nothing. A finished landing goes IDLE.
        """
        moving = (self.state == FLYING) | (self.state == LANDING)
        if not np.any(moving):
            return self.state != DISABLED, self._null_modes, self._null_values
        modes, values = self._null_modes.copy(), self._null_values.copy()
        position, velocity, acceleration, finished = self.segments.evaluate(t)
        for i, trajectory in self.uploaded.items():
            position[i], velocity[i], acceleration[i], finished[i] = trajectory.evaluate(t)
        self.finished = finished | ~self.has_trajectory
        landed = (self.state == LANDING) & finished
        self.state[landed] = IDLE
        moving &= ~landed
        modes[moving, sp.MODE_X] = sp.ABS
        modes[moving, sp.MODE_Y] = sp.ABS
        modes[moving, sp.MODE_Z] = sp.ABS
        modes[moving, sp.MODE_YAW] = sp.ABS
        values[moving, sp.POS_X:sp.POS_Z + 1] = position[moving, :3]
        values[moving, sp.VEL_X:sp.VEL_Z + 1] = velocity[moving, :3]
        values[moving, sp.ACC_X:sp.ACC_Z + 1] = acceleration[moving, :3]
        values[moving, sp.ATT_YAW] = np.degrees(position[moving, 3])
        values[moving, sp.RATE_YAW] = np.degrees(velocity[moving, 3])
        return self.state != DISABLED, modes, values

    def quiet(self, priority: np.ndarray) -> bool:
        """Whether this step's injection can change nothing: every planner DISABLED, or IDLE under a setpoint
        whose priority (N,) the HIGHLEVEL null setpoint cannot override (the lockstep may then run on without it)."""
        overridden = (self.state == IDLE) & (priority > PRIORITY_HIGHLEVEL)
        return bool(((self.state == DISABLED) | overridden).all())

    def active(self) -> np.ndarray:
        """(N,) True while FLYING or LANDING (supervisor.info bit 8)."""
        return (self.state == FLYING) | (self.state == LANDING)
