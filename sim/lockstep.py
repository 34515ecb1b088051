"""The swarm's lockstep in one compiled call: 1 kHz ticks, the 100 Hz estimator period, the 25 Hz supervisor.

`run_lockstep` advances every drone to a target tick. At the start of each 10 ms period (every
4th also the supervisor and the battery) it takes the commander's setpoints with the
supervisor's level-out override and motor permission and runs the stabilizer loop
(sim.control_stack.stabilizer) to the period's end; there the IMU reading averaged over the period drives the
Kalman prediction, the LPS measurements of the period are generated and fused, and the motor
thrust is summed for the battery. Whatever needs Python between periods (the high-level
commander's injection, faults switching on) is done by the caller before a one-period call.
One call costs one dispatch, so the caller runs many periods per call in steady flight. A large
swarm runs its two halves in two threads at once (sim.lockstep_thread).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sim.battery import BatteryState, battery_update
from sim.control_stack import setpoint as sp
from sim.control_stack.commander import Commanded
from sim.control_stack.estimator import (
    STATE_SIZE,
    EstimatorState,
    WorldEstimate,
    finalize_all,
    fuse_tdoa,
    predict_all,
    reset_rows,
    world_estimate,
)
from sim.control_stack.kernel_constants import KernelConstants
from sim.control_stack.stabilizer import Controllers, run_main_loop
from sim.control_stack.supervisor import (
    FLYING,
    IS_MOTORS_ALLOWED,
    WARNING_LEVEL_OUT,
    SupervisorState,
    supervisor_update,
)
from sim.dynamics import Bodies, Motors
from sim.imu import ImuState, imu_sample
from sim.jit import atomic_load, atomic_store, inlined_kernel, kernel
from sim.kernel_records import borrowed_record
from sim.lps import LpsState, measure_tags
from sim.params import KernelParams

LOCO_MODE_AUTO = 0
STOP = -1  # the job number that tells a serving thread to return


class Clock(NamedTuple):
    """The lockstep's counters (one-element int64 arrays the kernel advances), its fixed rates and the anchors' ranging
    mode (loco.mode's number)."""

    tick: np.ndarray  # main-loop ticks run so far
    summed_ticks: np.ndarray  # ticks summed into the IMU average of the current period
    thrust_samples: np.ndarray  # periods summed into the battery's thrust since its last update
    ticks_per_period: int
    ticks_per_supervisor: int
    anchor_loco_mode: int


def start_clock(ticks_per_period: int, ticks_per_supervisor: int, anchor_loco_mode: int) -> Clock:
    """A clock at tick 0 with nothing summed."""
    return Clock(*(np.zeros(1, dtype=np.int64) for _ in range(3)), ticks_per_period, ticks_per_supervisor, anchor_loco_mode)


class Handoff(NamedTuple):
    """One-element int64 arrays between a caller and the thread that runs a half of the swarm (sim.lockstep_thread)."""

    target: np.ndarray  # the tick a call (a job) runs to
    polls: np.ndarray  # 0: run once and return; else serve jobs, returning after this many polls without one
    job: np.ndarray  # the newest job's number, or STOP
    done: np.ndarray  # the number of the last job finished
    parked: np.ndarray  # 1 while the serving thread waits outside the kernel to be woken


def new_handoff(polls: int = 0) -> Handoff:
    """A hand-off with no job yet that runs once per call (polls 0) or serves that many polls."""
    handoff = Handoff(*(np.zeros(1, dtype=np.int64) for _ in range(5)))
    handoff.polls[0] = polls
    return handoff


class LockstepState(NamedTuple):
    """Every record the lockstep advances: its clock and the subsystems' records (see each owner)."""

    clock: Clock
    commanded: Commanded
    params: KernelParams
    k: KernelConstants
    bodies: Bodies
    motors: Motors
    controllers: Controllers
    imu: ImuState
    supervisor: SupervisorState
    battery: BatteryState
    estimator: EstimatorState
    lps: LpsState


def half_state(state: LockstepState) -> tuple[LockstepState, list[tuple[np.ndarray, np.ndarray]]]:
    """The state for a thread that runs a half of the swarm: its own copies of the arrays every call advances alike
    (the clock's counters, the LPS schedule and tag state) and its own TDoA buffers; and the pairs (copy, shared)
    to refresh the copies from before each call."""
    clock, lps = state.clock, state.lps
    own_clock = clock._replace(tick=clock.tick.copy(), summed_ticks=clock.summed_ticks.copy(),
                               thrust_samples=clock.thrust_samples.copy())
    own_lps = lps._replace(next_tx=lps.next_tx.copy(), heard_latest=lps.heard_latest.copy(),
                           heard_ever=lps.heard_ever.copy(), tags=np.empty_like(lps.tags), values=np.empty_like(lps.values))
    pairs = [(own_clock.tick, clock.tick), (own_clock.summed_ticks, clock.summed_ticks),
             (own_clock.thrust_samples, clock.thrust_samples), (own_lps.next_tx, lps.next_tx),
             (own_lps.heard_latest, lps.heard_latest), (own_lps.heard_ever, lps.heard_ever)]
    return state._replace(clock=own_clock, lps=own_lps), pairs


@inlined_kernel
def _effective_setpoints(modes, values, state, eff_modes, eff_values, lo, hi):
    """Drones lo..hi-1's setpoints with the supervisor's level-out override (x/y off, level, no yaw rate) into eff_*."""
    for i in range(lo, hi):
        for m in range(sp.N_MODES):
            eff_modes[i, m] = modes[i, m]
        for v in range(sp.N_VALUES):
            eff_values[i, v] = values[i, v]
        if state[i] == WARNING_LEVEL_OUT:
            eff_modes[i, sp.MODE_X] = sp.DISABLE
            eff_modes[i, sp.MODE_Y] = sp.DISABLE
            eff_modes[i, sp.MODE_ROLL] = sp.ABS
            eff_modes[i, sp.MODE_PITCH] = sp.ABS
            eff_modes[i, sp.MODE_YAW] = sp.VELOCITY
            eff_modes[i, sp.MODE_QUAT] = sp.DISABLE
            eff_values[i, sp.ATT_ROLL] = 0.0
            eff_values[i, sp.ATT_PITCH] = 0.0
            eff_values[i, sp.RATE_YAW] = 0.0


@inlined_kernel
def _any(mask, lo, hi):
    """Whether any of the entries lo..hi-1 of the bool array mask is True."""
    for i in range(lo, hi):
        if mask[i]:
            return True
    return False


@inlined_kernel
def _lps_out(t, outages):
    """Whether an LPS outage window (W, 2) [start, end) covers time t."""
    for w in range(outages.shape[0]):
        if outages[w, 0] <= t < outages[w, 1]:
            return True
    return False


@inlined_kernel
def _next_job(handoff, done):
    """The first job number other than done seen within handoff.polls polls, else done."""
    for _ in range(handoff.polls[0]):
        job = atomic_load(handoff.job, 0)
        if job != done:
            return job
    return done


@kernel
def publish(handoff, job):
    """Hand job (or STOP) to the serving thread; returns whether it is parked and must be woken."""
    atomic_store(handoff.job, 0, job)
    return atomic_load(handoff.parked, 0) == 1


@kernel
def park(handoff):
    """The serving thread is about to wait to be woken: returns whether a job (or STOP) came meanwhile."""
    atomic_store(handoff.parked, 0, 1)
    return atomic_load(handoff.job, 0) != handoff.done[0]


@kernel
def finish(handoff):
    """Mark the newest job done (the serving thread failed on it: the caller raises its error)."""
    atomic_store(handoff.done, 0, atomic_load(handoff.job, 0))


@kernel
def wait_done(handoff, job, polls):
    """Whether job is done within `polls` polls (the caller spins without the GIL)."""
    for _ in range(polls):
        if atomic_load(handoff.done, 0) == job:
            return True
    return False


@kernel
def run_lockstep(handoff, state, pool, lo, hi):
    """Run drones lo..hi-1 from tick state.clock.tick to handoff.target (the records' shapes in their owners).

    A drone's computation reads only its own rows, its own random numbers (every drone's draws
    advance the pool's cursor as in a whole-swarm run) and the shared counters (the clock's, the
    LPS schedule, the pool's cursor), which advance alike for any lo..hi. So two calls on the
    halves of the swarm, each with its own counters, LPS tag state, cursor and TDoA buffers
    (half_state), may run at once and give the whole-swarm run's numbers, provided no drone's
    battery shuts down meanwhile (the other half's drones must keep listening to the LPS as they
    did at the start).

    With handoff.polls > 0 the call serves a thread of its own: it runs each new job (the
    hand-off's fields) to its target, and returns on STOP or after that many polls without a job.
    """
    state, pool = borrowed_record(state), borrowed_record(pool)
    clock, commanded, params, k, bodies, motors, controllers, imu, sup, battery, est, lps = state
    n = bodies.pos.shape[0]
    per_period, per_supervisor = clock.ticks_per_period, clock.ticks_per_supervisor
    dt_tick = k.dt
    setpoints = sp.Setpoints(np.empty_like(commanded.modes), np.empty_like(commanded.values))
    estimate = WorldEstimate(np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 4)), np.empty((n, 3)))
    flying = np.empty(n, dtype=np.bool_)
    listening = np.empty(n, dtype=np.bool_)
    scratch = np.empty(STATE_SIZE)
    tick_of, summed_of, samples_of = clock.tick, clock.summed_ticks, clock.thrust_samples
    serving = handoff.polls[0] > 0
    if serving:
        atomic_store(handoff.parked, 0, 0)
    done = handoff.done[0]
    while True:
        job = _next_job(handoff, done) if serving else done
        if serving and (job == STOP or job == done):
            return
        target_tick = handoff.target[0]
        while tick_of[0] < target_tick:
            tick = tick_of[0]
            if tick % per_period == 0 and tick % per_supervisor == 0:
                supervisor_update(tick * dt_tick, sup, commanded.timestamp, imu.acc, params, lo, hi)
                if samples_of[0] > 0:
                    battery_update(samples_of[0] * per_period * dt_tick, battery.thrust_sum, float(samples_of[0]),
                                   battery, lo, hi)
                    battery.thrust_sum[lo:hi] = 0.0
                    samples_of[0] = 0
            _effective_setpoints(commanded.modes, commanded.values, sup.state, setpoints.modes, setpoints.values, lo, hi)
            for i in range(lo, hi):
                motors.allowed[i] = IS_MOTORS_ALLOWED[sup.state[i]] and not sup.emergency[i] and battery.powered[i]
            world_estimate(est, estimate, lo, hi)
            ticks = min(target_tick - tick, per_period - tick % per_period)
            run_main_loop(ticks, tick, setpoints, estimate, bodies, motors, controllers, params, k, imu, lo, hi)
            tick_of[0] += ticks
            summed_of[0] += ticks
            if tick_of[0] % per_period != 0:
                continue
            summed = summed_of[0]
            dt = summed * dt_tick
            for i in range(lo, hi):
                for axis in range(3):
                    imu.acc_sum[i, axis] /= summed
                    imu.gyro_sum[i, axis] /= summed
            imu_sample(imu.acc_sum, imu.gyro_sum, dt, imu, pool, lo, hi)
            imu.acc_sum[lo:hi] = 0.0
            imu.gyro_sum[lo:hi] = 0.0
            summed_of[0] = 0
            for i in range(lo, hi):
                flying[i] = sup.state[i] == FLYING or sup.state[i] == WARNING_LEVEL_OUT
                for axis in range(3):
                    est.acc[i, axis] = imu.acc[i, axis]
            predict_all(est, imu.acc, imu.gyro, flying, dt, lo, hi)
            t_end = tick_of[0] * dt_tick
            out = _lps_out(t_end - dt, lps.outages)
            for i in range(n):
                mode = params.values[i, params.loco_mode]
                mode_ok = mode == LOCO_MODE_AUTO or mode == clock.anchor_loco_mode
                listening[i] = not out and battery.powered[i] and mode_ok
            count, total = measure_tags(t_end, bodies.pos, listening, lps, pool, lo, hi)
            if total > 0:
                fuse_tdoa(est, lps.tags, lps.values, count, lps.known_anchors, lps.k.firmware_std, scratch)
                lost = finalize_all(est, lo, hi)
                if _any(lost, lo, hi):
                    reset_rows(lost, est.initial_positions, est)
            thrust = motors.thrust
            for i in range(lo, hi):
                battery.thrust_sum[i] += thrust[i, 0] + thrust[i, 1] + thrust[i, 2] + thrust[i, 3]
            samples_of[0] += 1
        if not serving:
            return
        done = job
        atomic_store(handoff.done, 0, done)
