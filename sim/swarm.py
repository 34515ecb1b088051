"""CrazyflieSwarm: the whole simulated fleet of Crazyflie 2.1 with Loco decks, in lockstep at 1 kHz.

It owns, over N drones: the bodies (sim.dynamics), the firmware (param store, commander,
high-level commander, supervisor, PID or Mellinger controller, power distribution), the Kalman
estimator fed by the IMU and the LPS, the battery and the fault plan. One seeded Generator
drives everything random; the same inputs and seed give the same arrays bit for bit.

Used by CrazyflieTransport (in process) and by the emulated firmware (one drone per CRTP link,
under the server's own lock). Per-drone calls mirror the CRTP services: commander setpoints,
high-level commands returning the firmware's codes, supervisor requests, localization packets.
A call to a drone whose radio link is lost never arrives: it is dropped and returns None.

Timing: `step(duration_s)` runs main-loop ticks; every 10 ms (100 Hz) the high-level commander
injects, every 40 ms (25 Hz) the supervisor updates, and at the end of each 10 ms the estimator
predicts with the averaged IMU and fuses the LPS measurements of that interval.
"""

from __future__ import annotations

import os

import numpy as np

from cfswarm.sim_config import FaultPlan
from firmware_params import AnchorLayout, load_anchors, load_crazyflie_constants
from firmware_params.anchors import LOCO_MODE_PARAM
from firmware_params.param_file import CONTROLLER_AUTO, CONTROLLER_MELLINGER, CONTROLLER_PID, KALMAN_ESTIMATOR
from sim.control_stack import commander as cmd
from sim import lockstep
from sim.control_stack import setpoint as sp
from sim.control_stack.attitude import firmware_rpy_deg
from sim.battery import Battery
from sim.control_stack.controller_mellinger import MELLINGER_PARAMS
from sim.control_stack.controller_pid import PID_GAIN_PARAMS
from sim.control_stack.stabilizer import pid_controllers
from sim.dynamics import Motors, resting_bodies
from sim.control_stack.estimator import KalmanEstimator
from sim.faults import FaultInjector, apply_boot_faults
from sim.control_stack.high_level_commander import DISABLED, HighLevelCommander
from sim.imu import NORMALS_PER_DRONE, Imu
from sim.kernel_records import FixedKernel
from sim.control_stack.kernel_constants import pack_kernel_constants
from sim.lps import UNIFORMS_PER_RECEPTION, Tdoa3Lps
from sim.tdoa_log import TdoaEngineLog
from sim.params import ParamError, ParamStore
from sim.random_pool import RandomPool
from sim.lockstep_thread import SecondHalf
from sim.control_stack.supervisor import Supervisor
from sim.wire import Reception, deliver_full_state, read_telemetry, send_full_state

CHUNK_PERIODS = 10  # estimator periods per compiled lockstep call at most (bounds the random numbers drawn ahead)
SPLIT_MIN_DRONES = 20  # from this swarm size on the lockstep's halves run in two threads (measured break-even: about 14)


def _cores() -> int:
    """The CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


class CrazyflieSwarm:
    """N simulated Crazyflies resting at starts (N,3) (floor at z = 0), anchors the LPS installation (None: the arena).

    The start positions are also written to kalman.initialX/Y/Z, as a swarm pilot does, so a
    kalman.resetEstimation restarts each filter where its drone stands. A swarm of at least
    split_min_drones (on two or more cores) runs its lockstep calls as two threads, one per half of
    the drones, with the same numbers as one thread (sim.lockstep.run_lockstep says why), while no
    powered drone's battery can die within a call; close() ends the second thread. The swarm
    belongs to the thread that steps it.
    """

    def __init__(
        self,
        n: int,
        starts: np.ndarray,
        rng: np.random.Generator,
        anchors: AnchorLayout | None = None,
        faults: FaultPlan | None = None,
        lps_noise: bool = True,
        imu_noise: bool = True,
        split_min_drones: int = SPLIT_MIN_DRONES,
    ):
        starts = np.asarray(starts, dtype=float).reshape(n, 3)
        faults = faults if faults is not None else FaultPlan()
        self.n = n
        self.constants = load_crazyflie_constants()
        self._k = pack_kernel_constants(self.constants)
        self._ticks_per_hl = round(self.constants.rate_main_loop_hz / self.constants.rate_high_level_commander_hz)
        self._ticks_per_supervisor = round(self.constants.rate_main_loop_hz / self.constants.rate_supervisor_hz)
        self._main_dt = 1.0 / self.constants.rate_main_loop_hz
        lps_rng, imu_rng, fault_rng = rng.spawn(3)
        self._pool = RandomPool(lps_rng)
        self.params = ParamStore(n)
        for axis, name in enumerate(("kalman.initialX", "kalman.initialY", "kalman.initialZ")):
            self.params.values[:, self.params.index(name)] = starts[:, axis].astype(np.float32)
        self._kernel_params = self.params.kernel_params(PID_GAIN_PARAMS, MELLINGER_PARAMS)
        self._install_param_behaviour()

        self.commander = cmd.Commander(n)
        self.hl = HighLevelCommander(n, starts)
        self.supervisor = Supervisor(n, self.constants)
        self.battery = Battery(n, self.constants, faults.battery_start_v)
        self.faults = FaultInjector(faults, n, fault_rng)
        self.anchors = anchors if anchors is not None else load_anchors()
        self.lps = Tdoa3Lps(self.anchors, lps_rng, outlier_rate=faults.lps_outlier_rate, noise_on=lps_noise, pool=self._pool)
        self.imu = Imu(n, imu_rng, noise_on=imu_noise, pool=self._pool)
        self.estimator = KalmanEstimator(n, starts)

        self._bodies = resting_bodies(starts, self.constants.gravity_mps2)
        self._pos = self._bodies.pos
        self._motors = Motors(np.zeros((n, 4)), np.zeros((n, 4)), np.zeros(n, dtype=bool), self.supervisor.record.last_motor_on)
        self._controllers = pid_controllers(n)
        self._controller_type = self._controllers.kind
        self._acc_reading, self._gyro_reading = self.imu.record.acc, self.imu.record.gyro  # the last IMU reading
        self._acc_reading[:, 2] = self.constants.gravity_mps2
        self._clock = lockstep.start_clock(self._ticks_per_hl, self._ticks_per_supervisor, LOCO_MODE_PARAM[self.anchors.mode])
        self._target_time = 0.0
        self._t = 0.0  # clock.tick * main-loop period, kept beside the clock the lockstep advances
        self._link_up = np.ones(n, dtype=bool)
        self._thrust_locked = np.ones(n, dtype=bool)  # legacy RPYT thrust lock, released by a zero-thrust packet
        self._last_packet = np.full(n, -np.inf)  # (N,) sim time of the last packet received
        apply_boot_faults(faults, self.params, self.lps)
        self._tdoa_log = TdoaEngineLog(self.lps, self.params, rng.spawn(1)[0])  # drawn only while a client logs it

        self._full_state = cmd.full_state_setpoint(
            np.zeros(3), np.zeros(3), np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3)
        )  # the row of a full-state setpoint with level attitude and zero rates; deliver_full_state fills in the motion
        self._wire = np.empty((3, n, 3))  # the last setpoints as quantised on the wire
        self._reception = Reception(self._link_up, self._last_packet, np.empty(n, dtype=bool))
        self._telemetry_arrays = (self.estimator.record.x, self.estimator.record.rotation, self._pos, self._link_up,
                                  self.battery.powered)
        period_s = self._ticks_per_hl * self._main_dt
        sends = self.lps.max_sends(period_s)
        self._uniforms_per_period = sends * (1 + UNIFORMS_PER_RECEPTION * n)
        self._normals_per_period = sends * n + NORMALS_PER_DRONE * n
        self._handoff = lockstep.new_handoff()  # a one-off call's target tick
        self._lockstep_state = lockstep.LockstepState(
            self._clock, self.commander.record, self._kernel_params, self._k, self._bodies, self._motors, self._controllers,
            self.imu.record, self.supervisor.record, self.battery.record, self.estimator.record,
            self.lps.record(n, self.faults.lps_outage_windows, sends * n),
        )
        self._run = FixedKernel(lockstep.run_lockstep)
        self._second_half: SecondHalf | None = None
        if n >= max(split_min_drones, 2) and _cores() >= 2:
            self._second_half = SecondHalf(*lockstep.half_state(self._lockstep_state), n // 2, n)
            chunk_s = (CHUNK_PERIODS + self._ticks_per_supervisor // self._ticks_per_hl) * period_s
            self._split_soc = self.battery.safe_soc(chunk_s, self.constants.thrust_max_n)
        self._supervisor_step(0.0)

    def close(self) -> None:
        """End the lockstep's second thread, if it runs one; safe to call twice (a later step starts it again)."""
        if self._second_half is not None:
            self._second_half.close()

    # ----- time -------------------------------------------------------------------------------

    @property
    def t(self) -> float:
        """Simulated time in seconds (main-loop ticks / 1000)."""
        return self._t

    def step(self, duration_s: float) -> None:
        """Advance the whole swarm by duration_s seconds in lockstep 1 kHz ticks (fractions carry over).

        In steady flight (no high-level commander injecting, no drone loss to come) the compiled
        lockstep runs up to CHUNK_PERIODS estimator periods per call; otherwise one period at a
        time, after the high-level commander's injection and the faults that switch on.
        """
        if duration_s < 0:
            raise ValueError(f"cannot step the simulation backwards ({duration_s} s)")
        self._target_time += duration_s
        target_tick = int(round(self._target_time / self._main_dt))
        per_period = self._ticks_per_hl
        tick = int(self._clock.tick[0])
        while tick < target_tick:
            period_start = tick - tick % per_period
            end = min(target_tick, period_start + CHUNK_PERIODS * per_period)
            if self.faults.pending() or not self.hl.quiet(self.commander.priority):
                if tick == period_start:
                    self._hundred_hz()
                end = min(target_tick, period_start + per_period)
            periods = -(-(end - period_start) // per_period)
            self._pool.reserve(periods * self._uniforms_per_period, periods * self._normals_per_period)
            self._run_lockstep(end)
            tick = int(self._clock.tick[0])
            self._t = tick * self._main_dt

    def _run_lockstep(self, target_tick: int) -> None:
        """One compiled lockstep call to target_tick: in two threads when the swarm is split and no battery can die meanwhile."""
        pool = self._pool.record
        self._handoff.target[0] = target_tick
        second = self._second_half
        if second is None or self.battery.lowest_powered_soc() <= self._split_soc:
            self._run(self._handoff, self._lockstep_state, pool, 0, self.n)
            return
        second.start(target_tick, pool)
        try:
            self._run(self._handoff, self._lockstep_state, pool, 0, second.lo)
        finally:
            second.join()

    def _hundred_hz(self) -> None:
        """Faults that switch on and the high-level commander's injection (the lockstep runs the supervisor)."""
        t = self.t
        link_lost, power_lost = self.faults.lost(t)
        self._link_up &= ~link_lost
        if np.any(power_lost):
            self.battery.cut(power_lost)
        inject, modes, values = self.hl.setpoints(t)
        self.commander.set(inject & self.supervisor.can_fly(), modes, values, cmd.PRIORITY_HIGHLEVEL, t)

    def _supervisor_step(self, t: float) -> None:
        """One supervisor update outside the lockstep (at boot)."""
        self.supervisor.update(t, self.commander.timestamp, self._acc_reading, self._kernel_params)

    # ----- params -----------------------------------------------------------------------------

    def _install_param_behaviour(self) -> None:
        p = self.params
        p.on_write("stabilizer.controller", self._on_controller)
        p.on_write("stabilizer.estimator", self._on_estimator)
        p.on_write("kalman.resetEstimation", self._on_reset_estimation)

    def _on_controller(self, i: int, value: float) -> None:
        """0 (auto) resolves to PID as in the firmware; 1 PID and 2 Mellinger are modelled."""
        if value == CONTROLLER_AUTO:
            value = CONTROLLER_PID
            self.params.set_internal(i, "stabilizer.controller", value)
        if value not in (CONTROLLER_PID, CONTROLLER_MELLINGER):
            self.params.set_internal(i, "stabilizer.controller", self._controller_type[i])
            raise ParamError(
                f"stabilizer.controller = {int(value)} is not modelled by the simulator; use 1 (PID) or 2 (Mellinger)"
            )
        self._controller_type[i] = int(value)

    def _on_estimator(self, i: int, value: float) -> None:
        """With a Loco deck the firmware runs the Kalman filter; other estimators are not modelled."""
        if value != KALMAN_ESTIMATOR:
            self.params.set_internal(i, "stabilizer.estimator", KALMAN_ESTIMATOR)
            raise ParamError(f"stabilizer.estimator = {int(value)} is not modelled by the simulator; use 2 (Kalman)")

    def _on_reset_estimation(self, i: int, value: float) -> None:
        """Nonzero re-initialises drone i's Kalman filter at kalman.initialX/Y/Z; the param then reads 0."""
        if value != 0:
            mask = np.zeros(self.n, dtype=bool)
            mask[i] = True
            initial = np.zeros((self.n, 3))
            initial[i] = [self.params.get(i, f"kalman.initial{axis}") for axis in "XYZ"]
            self.estimator.reset(mask, initial)
            self.params.set_internal(i, "kalman.resetEstimation", 0)

    # ----- links ------------------------------------------------------------------------------

    def _receive(self, i: int) -> bool:
        """A packet for drone i arrives if its link is up (and then counts as radio activity)."""
        if not self._link_up[i]:
            return False
        self._last_packet[i] = self.t
        return True

    # ----- commander --------------------------------------------------------------------------

    def _send_setpoint(self, i: int, row: tuple[np.ndarray, np.ndarray]) -> bool | None:
        if not self._receive(i):
            return None
        modes = np.zeros((self.n, sp.N_MODES), dtype=np.int64)
        values = np.zeros((self.n, sp.N_VALUES))
        modes[i], values[i] = row
        mask = np.zeros(self.n, dtype=bool)
        mask[i] = True
        accepted = self.commander.set(mask, modes, values, cmd.PRIORITY_CRTP, self.t)
        self.hl.preempt(accepted)
        return bool(accepted[i])

    def send_stop(self, i: int) -> bool | None:
        """Generic stop setpoint (type 0): motors off. Returns whether the commander accepted it."""
        return self._send_setpoint(i, cmd.stop_setpoint())

    def send_velocity_world(self, i: int, vx: float, vy: float, vz: float, yawrate_deg: float) -> bool | None:
        """World-frame velocity setpoint (type 8): m/s and deg/s (positive CCW)."""
        return self._send_setpoint(i, cmd.velocity_world_setpoint(vx, vy, vz, yawrate_deg))

    def send_hover(self, i: int, vx_body: float, vy_body: float, yawrate_deg: float, z: float) -> bool | None:
        """Hover setpoint (type 10): body-frame velocity, yaw rate, absolute height."""
        return self._send_setpoint(i, cmd.hover_setpoint(vx_body, vy_body, yawrate_deg, z))

    def send_position(self, i: int, x: float, y: float, z: float, yaw_deg: float) -> bool | None:
        """Position setpoint (type 7): absolute position (m) and yaw (deg)."""
        return self._send_setpoint(i, cmd.position_setpoint(x, y, z, yaw_deg))

    def send_full_state(self, i: int, pos, vel, acc, quat_xyzw, rates_rad) -> bool | None:
        """Full-state setpoint (type 6): position, velocity, acceleration (3,) each, quaternion (4,), body rates rad/s (3,)."""
        return self._send_setpoint(i, cmd.full_state_setpoint(pos, vel, acc, quat_xyzw, rates_rad))

    def send_zdistance(self, i: int, roll: float, pitch: float, yawrate: float, z: float) -> bool | None:
        """z-distance setpoint (type 9): roll, pitch (deg), yaw rate (deg/s), absolute height (m)."""
        return self._send_setpoint(i, cmd.zdistance_setpoint(roll, pitch, yawrate, z))

    def send_manual(self, i: int, roll: float, pitch: float, yawrate: float, thrust_percent: float, rate: bool = False) -> bool | None:
        """Manual setpoint (type 11): angles or rates (deg, deg/s), yaw rate, thrust in percent."""
        return self._send_setpoint(i, cmd.manual_setpoint(roll, pitch, yawrate, thrust_percent, rate))

    def send_legacy_rpyt(self, i: int, roll: float, pitch: float, yawrate: float, thrust: float) -> bool | None:
        """Legacy RPYT setpoint (port 3) as the firmware decodes it: thrust 0..60000, yaw rate negated.

        Thrust lock: after boot the thrust is forced to 0 until one packet with thrust 0 arrives.
        """
        if self._link_up[i] and self._thrust_locked[i]:
            self._thrust_locked[i] = thrust != 0
            thrust = 0.0
        return self._send_setpoint(i, cmd.legacy_rpyt_setpoint(roll, pitch, yawrate, thrust))

    def notify_setpoint_stop(self, i: int) -> None:
        """Notify setpoint stop (port 7 ch 1): the current setpoint's priority drops so the HL commander can take over."""
        if self._receive(i):
            self.commander.relax_priority(i)

    def send_full_state_all(self, mask: np.ndarray, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> np.ndarray:
        """Full-state setpoints to every drone in mask (N,) at once: pos, vel, acc (N,3); level attitude, zero rates.

        Drones whose link is down drop the packet. Returns the (N,) mask the commanders accepted.
        """
        accepted = np.empty(self.n, dtype=bool)
        deliver_full_state(
            np.ascontiguousarray(mask, dtype=bool), *(np.ascontiguousarray(a, dtype=float) for a in (pos, vel, acc)),
            self._full_state, cmd.PRIORITY_CRTP, self.t, self.commander.record,
            Reception(self._link_up, self._last_packet, accepted),
        )
        self.hl.preempt(accepted)
        return accepted

    def send_full_state_quantised(self, mask: np.ndarray, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray,
                                  finite: np.ndarray) -> bool:
        """send_full_state_all of the setpoints quantised as on the wire (sim.wire.quantise_full_state), in one call.

        mask (N,) bool and pos, vel, acc (N,3) float must be C-contiguous. If a setpoint is not
        finite nothing is sent: returns False, and finite (N,) says whose are.
        """
        if not send_full_state(pos, vel, acc, self._wire, finite, mask, self._full_state, cmd.PRIORITY_CRTP, self._t,
                               self.commander.record, self._reception):
            return False
        self.hl.preempt(self._reception.accepted)
        return True

    # ----- high-level commander ---------------------------------------------------------------

    def _hl_blocked(self, i: int) -> bool:
        return not bool(self.supervisor.can_fly()[i])

    def _estimate_of(self, i: int) -> tuple[np.ndarray, float]:
        yaw = float(np.radians(firmware_rpy_deg(self.estimator.quaternion[i:i + 1])[0, 2]))
        return self.estimator.position[i], yaw

    def hl_takeoff(self, i: int, height: float, yaw_rad: float, use_current_yaw: bool, duration: float) -> int | None:
        """HL takeoff to an absolute height over duration s: 0 ok, 1 not IDLE, 16 blocked by the supervisor."""
        if not self._receive(i):
            return None
        pos, yaw = self._estimate_of(i)
        return self.hl.takeoff(i, self.t, self._hl_blocked(i), pos, yaw, height, yaw_rad, use_current_yaw, duration)

    def hl_land(self, i: int, height: float, yaw_rad: float, use_current_yaw: bool, duration: float) -> int | None:
        """HL land to an absolute height over duration s, then motors off: 0 ok, 1 already landing, 16 blocked."""
        if not self._receive(i):
            return None
        pos, yaw = self._estimate_of(i)
        return self.hl.land(i, self.t, self._hl_blocked(i), pos, yaw, height, yaw_rad, use_current_yaw, duration)

    def hl_go_to(self, i: int, x: float, y: float, z: float, yaw_rad: float, duration: float,
                 relative: bool = False, linear: bool = False) -> int | None:
        """HL go_to (absolute, or relative to the current setpoint) over duration s: 0 ok, 16 blocked."""
        if not self._receive(i):
            return None
        pos, yaw = self._estimate_of(i)
        return self.hl.go_to(i, self.t, self._hl_blocked(i), pos, yaw, np.array([x, y, z]), yaw_rad, duration, relative, linear)

    def hl_start_trajectory(self, i: int, trajectory, relative_position: bool, relative_yaw: bool) -> int | None:
        """HL start of an uploaded trajectory (sim.control_stack.planner.PiecewiseTrajectory, t_begin now): 0 ok, 16 blocked."""
        if not self._receive(i):
            return None
        pos, yaw = self._estimate_of(i)
        trajectory.t_begin = self.t
        return self.hl.start_trajectory(i, self.t, self._hl_blocked(i), pos, yaw, trajectory, relative_position, relative_yaw)

    def hl_stop(self, i: int) -> int | None:
        """HL stop: planner IDLE, motors off. 0 ok, 16 blocked."""
        if not self._receive(i):
            return None
        return self.hl.stop(i, self._hl_blocked(i))

    # ----- supervisor -------------------------------------------------------------------------

    def arm(self, i: int, do_arm: bool) -> tuple[bool, bool] | None:
        """Supervisor arm/disarm request: (success, is_armed)."""
        if not self._receive(i):
            return None
        return self.supervisor.arm(i, do_arm)

    def recover(self, i: int) -> tuple[bool, bool] | None:
        """Supervisor recover request after a crash: (success, recovered)."""
        if not self._receive(i):
            return None
        return self.supervisor.recover(i)

    def emergency_stop(self, i: int) -> None:
        """Latching emergency stop: motors stop at once, then Locked (a reboot is needed)."""
        if self._receive(i):
            self.supervisor.emergency_stop(i)

    def emergency_stop_keepalive(self, i: int) -> None:
        """Emergency-stop watchdog keep-alive; after the first, 1000 ms without one is an emergency stop."""
        if self._receive(i):
            self.supervisor.keepalive(i, self.t)

    def info(self, i: int) -> int:
        """supervisor.info bitfield (uint16, crazyflie-facts D.6) of drone i."""
        return int(self.supervisor_info[i])

    # ----- localization -----------------------------------------------------------------------

    def external_position(self, i: int, x: float, y: float, z: float) -> None:
        """External position (port 6 ch 0) fused by drone i's Kalman filter with std locSrv.extPosStdDev."""
        if not self._receive(i):
            return
        mask = np.zeros(self.n, dtype=bool)
        mask[i] = True
        positions = np.zeros((self.n, 3))
        positions[i] = (x, y, z)
        self.estimator.update_position(mask, positions, self.params.get(i, "locSrv.extPosStdDev"))

    def set_anchor_position(self, i: int, anchor_id: int, x: float, y: float, z: float) -> bool | None:
        """LPP short packet through drone i: the anchor stores (x, y, z) and broadcasts it to every tag.

        Returns the firmware's best-effort success (False for an anchor id the installation lacks).
        """
        if not self._receive(i):
            return None
        if anchor_id not in self.anchors.ids:
            return False
        self.lps.set_known_positions(np.array([anchor_id]), np.array([[x, y, z]], dtype=float))
        return True

    def known_anchor_positions(self, i: int) -> dict[int, tuple[tuple[float, float, float], bool]]:
        """Anchor id -> ((x, y, z), valid) as drone i's LOCO2 memory reports it: valid once the tag heard the anchor."""
        known = self.lps.known_positions
        return {
            int(anchor_id): (tuple(float(v) for v in known[k]), bool(self.lps.heard_ever[i, k]))
            for k, anchor_id in enumerate(self.anchors.ids)
        }

    # ----- arrays for logging (read-only views) -----------------------------------------------

    @staticmethod
    def _read_only(array: np.ndarray) -> np.ndarray:
        view = array.view()
        view.flags.writeable = False
        return view

    @property
    def truth_position(self) -> np.ndarray:
        """(N,3) true positions, m."""
        return self._read_only(self._pos)

    @property
    def truth_velocity(self) -> np.ndarray:
        """(N,3) true velocities, m/s."""
        return self._read_only(self._bodies.vel)

    @property
    def truth_quaternion(self) -> np.ndarray:
        """(N,4 xyzw) true attitudes."""
        return self._read_only(self._bodies.quat)

    @property
    def est_position(self) -> np.ndarray:
        """(N,3) onboard estimate (stateEstimate.x/y/z), m."""
        return self._read_only(self.estimator.position)

    def telemetry(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """New arrays in one kernel call: the block (5, N, 3) of sim.wire.read_telemetry (stateEstimate.x/y/z m and
        vx/vy/vz m/s, the true positions, a second copy of the estimate), live (N,) (link up, powered, finite
        estimate), and whether every drone is live."""
        block = np.empty((5, self.n, 3))
        live = np.empty(self.n, dtype=bool)
        everyone = read_telemetry(*self._telemetry_arrays, block, live)
        return block, live, everyone

    @property
    def est_velocity(self) -> np.ndarray:
        """(N,3) stateEstimate.vx/vy/vz, m/s."""
        return self._read_only(self.estimator.velocity)

    @property
    def est_acceleration(self) -> np.ndarray:
        """(N,3) stateEstimate.ax/ay/az in m/s^2, gravity removed."""
        return self._read_only(self.estimator.acceleration)

    @property
    def est_quaternion(self) -> np.ndarray:
        """(N,4 xyzw) stateEstimate.qx/qy/qz/qw."""
        return self._read_only(self.estimator.quaternion)

    @property
    def est_rpy_deg(self) -> np.ndarray:
        """(N,3) stateEstimate.roll/pitch/yaw in degrees, pitch with the firmware's (negated) sign."""
        return self._read_only(firmware_rpy_deg(self.estimator.quaternion))

    @property
    def kalman_variance(self) -> np.ndarray:
        """(N,3) kalman.varPX/varPY/varPZ, m^2."""
        return self._read_only(self.estimator.variance_position)

    @property
    def vbat(self) -> np.ndarray:
        """(N,) pm.vbat, V."""
        return self._read_only(self.battery.vbat)

    @property
    def pm_state(self) -> np.ndarray:
        """(N,) pm.state (0 battery, 3 low power, 4 shut down)."""
        return self._read_only(self.battery.pm_state())

    @property
    def motor_cmd(self) -> np.ndarray:
        """(N,4) motor.m1..m4 commands, 0..65535."""
        return self._read_only(self._motors.cmd)

    @property
    def thrust_cmd(self) -> np.ndarray:
        """(N,) the controller's thrust command (stabilizer.thrust), motor units."""
        return self._read_only(self._controllers.control[:, 3])

    @property
    def gyro_deg(self) -> np.ndarray:
        """(N,3) gyro.x/y/z, deg/s (the last IMU reading)."""
        return self._read_only(np.degrees(self._gyro_reading))

    @property
    def acc_g(self) -> np.ndarray:
        """(N,3) acc.x/y/z, g (the last IMU reading)."""
        return self._read_only(self._acc_reading / self.constants.gravity_mps2)

    @property
    def supervisor_info(self) -> np.ndarray:
        """(N,) supervisor.info bitfields (uint16)."""
        return self._read_only(self.supervisor.info(self.hl.active(), self.hl.finished, self.hl.state == DISABLED))

    @property
    def logged_tdoa(self) -> np.ndarray:
        """(N,) tdoaEngine.tdoa: the distance difference of the anchor pair tdoaEngine.logId/logOthrId select, m."""
        return self._tdoa_log.values(self._pos)

    @property
    def loco_mode(self) -> np.ndarray:
        """(N,) log loco.mode: the mode ranging runs in (auto locks onto the anchors' mode)."""
        mode = self.params.column("loco.mode")
        return self._read_only(np.where(mode == 0, LOCO_MODE_PARAM[self.anchors.mode], mode).astype(np.uint8))

    @property
    def radio_connected(self) -> np.ndarray:
        """(N,) radio.isConnected: a packet arrived within RADIO_ACTIVITY_TIMEOUT_MS (1 s)."""
        recent = self.t - self._last_packet < self.constants.radio_activity_timeout_s
        return self._read_only(recent & self._link_up)

    @property
    def link_up(self) -> np.ndarray:
        """(N,) True while the drone's radio link works (false after a lost-link or power fault)."""
        return self._read_only(self._link_up & self.battery.powered)
