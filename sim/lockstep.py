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

import numpy as np

from sim.control_stack import setpoint as sp
from sim.battery import battery_update
from sim.jit import atomic_load, atomic_store, borrowed, inlined_kernel, kernel
from sim.control_stack.estimator import (
    STATE_SIZE,
    finalize_all,
    fuse_tdoa,
    predict_all,
    reset_rows,
    world_estimate,
)
from sim.imu import imu_sample
from sim.lps import KNOWN_POSITIONS, measure_tags
from sim.control_stack.stabilizer import run_main_loop
from sim.control_stack.supervisor import (
    EMERGENCY,
    FLYING,
    IS_MOTORS_ALLOWED,
    LAST_MOTOR_ON,
    SUPERVISOR_PARAMS,
    WARNING_LEVEL_OUT,
    supervisor_update,
)

# Slots of the clock array (int64): the lockstep's counters, then its fixed rates and the anchors' ranging mode.
TICK = 0  # main-loop ticks run so far
SUMMED_TICKS = 1  # ticks summed into the IMU average of the current period
THRUST_SAMPLES = 2  # periods summed into the battery's thrust since its last update
TICKS_PER_PERIOD = 3
TICKS_PER_SUPERVISOR = 4
ANCHOR_LOCO_MODE = 5
CLOCK_SIZE = 6

# Slots of the hand-off array (int64) between a caller and the thread that runs a half of the swarm (sim.lockstep_thread).
TARGET = 0  # the tick a call (a job) runs to
POLLS = 1  # 0: run once and return; else serve jobs, returning after this many polls without one
JOB = 2  # the newest job's number, or STOP
DONE = 3  # the number of the last job finished
PARKED = 4  # 1 while the serving thread waits outside the kernel to be woken
HANDOFF_SIZE = 5
STOP = -1

# The params the lockstep reads, in the order of its param index array: the supervisor's, then loco.mode.
LOCKSTEP_PARAMS = (*SUPERVISOR_PARAMS, "loco.mode")
P_LOCO_MODE = len(SUPERVISOR_PARAMS)
LOCO_MODE_AUTO = 0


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
    """The first job number other than done seen within handoff[POLLS] polls, else done."""
    for _ in range(handoff[POLLS]):
        job = atomic_load(handoff, JOB)
        if job != done:
            return job
    return done


@kernel
def publish(handoff, job):
    """Hand job (or STOP) to the serving thread; returns whether it is parked and must be woken."""
    atomic_store(handoff, JOB, job)
    return atomic_load(handoff, PARKED) == 1


@kernel
def park(handoff):
    """The serving thread is about to wait to be woken: returns whether a job (or STOP) came meanwhile."""
    atomic_store(handoff, PARKED, 1)
    return atomic_load(handoff, JOB) != handoff[DONE]


@kernel
def finish(handoff):
    """Mark the newest job done (the serving thread failed on it: the caller raises its error)."""
    atomic_store(handoff, DONE, atomic_load(handoff, JOB))


@kernel
def wait_done(handoff, job, polls):
    """Whether job is done within `polls` polls (the caller spins without the GIL)."""
    for _ in range(polls):
        if atomic_load(handoff, DONE) == job:
            return True
    return False


@kernel
def run_lockstep(
    handoff, clock, modes, values, setpoint_timestamp, param_values, param_index, gidx_pid, gidx_mel, k,
    pos, vel, quat, omega, motor_thrust, motor_cmd, control, integ, prev, desired, mel_memory, prev_modes,
    controller_type, specific_force, acc_sum, gyro_sum, thrust_sum, readings,
    sup_state, sup_flags, sup_timers, sup_k, cells, powered, bat_k, ocv_soc, ocv_v, imu_bias, imu_k,
    est_x, est_q, est_rotation, est_cov, est_acc, est_level, est_initial, est_initial_variance, est_k, est_noise,
    lps_next_tx, lps_heard, lps_anchors, lps_wavevectors, lps_phases, lps_k, lps_outages, tdoa_tags, tdoa_values,
    uniform, normal, cursor, lo, hi,
):
    """Run drones lo..hi-1 from tick clock[TICK] to handoff[TARGET] (shapes as their owners in sim.swarm hold them).

    readings (2, N, 3) receives each period's accelerometer and gyro reading; tdoa_tags and
    tdoa_values are the LPS kernel's output buffers, large enough for one period. A drone's
    computation reads only its own rows, its own random numbers (every drone's draws advance
    the cursor as in a whole-swarm run) and the shared counters clock, lps_next_tx and cursor,
    which advance alike for any lo..hi. So two calls on the halves of the swarm, each with
    its own clock, lps_next_tx, lps_heard, cursor and tdoa buffers, may run at once and give
    the whole-swarm run's numbers, provided no drone's battery shuts down meanwhile (the
    other half's drones must keep listening to the LPS as they did at the start).

    With handoff[POLLS] > 0 the call serves a thread of its own: it runs each new job (the
    hand-off slots) to its target, and returns on STOP or after POLLS polls without a job.
    """
    est_x, est_cov, est_level, tdoa_tags, tdoa_values = (
        borrowed(est_x), borrowed(est_cov), borrowed(est_level), borrowed(tdoa_tags), borrowed(tdoa_values)
    )
    lps_anchors = borrowed(lps_anchors)
    n = pos.shape[0]
    per_period, per_supervisor = clock[TICKS_PER_PERIOD], clock[TICKS_PER_SUPERVISOR]
    dt_tick = k.dt
    eff_modes = np.empty_like(modes)
    eff_values = np.empty_like(values)
    allowed = np.empty(n, dtype=np.bool_)
    est_pos = np.empty((n, 3))
    est_vel = np.empty((n, 3))
    est_quat = np.empty((n, 4))
    flying = np.empty(n, dtype=np.bool_)
    listening = np.empty(n, dtype=np.bool_)
    scratch = np.empty(STATE_SIZE)
    est_rpy_fw = np.empty((n, 3))
    gyro_dps = np.empty(3)
    last_motor_on = sup_timers[LAST_MOTOR_ON]
    serving = handoff[POLLS] > 0
    if serving:
        atomic_store(handoff, PARKED, 0)
    done = handoff[DONE]
    while True:
        job = _next_job(handoff, done) if serving else done
        if serving and (job == STOP or job == done):
            return
        target_tick = handoff[TARGET]
        while clock[TICK] < target_tick:
            tick = clock[TICK]
            if tick % per_period == 0 and tick % per_supervisor == 0:
                supervisor_update(tick * dt_tick, sup_state, sup_flags, sup_timers, setpoint_timestamp, readings[0],
                                  param_values, param_index, sup_k, lo, hi)
                if clock[THRUST_SAMPLES] > 0:
                    battery_update(clock[THRUST_SAMPLES] * per_period * dt_tick, thrust_sum, float(clock[THRUST_SAMPLES]),
                                   cells, powered, bat_k, ocv_soc, ocv_v, lo, hi)
                    thrust_sum[lo:hi] = 0.0
                    clock[THRUST_SAMPLES] = 0
            _effective_setpoints(modes, values, sup_state, eff_modes, eff_values, lo, hi)
            for i in range(lo, hi):
                allowed[i] = IS_MOTORS_ALLOWED[sup_state[i]] and not sup_flags[EMERGENCY, i] and powered[i]
            world_estimate(est_x, est_q, est_rotation, est_pos, est_vel, est_quat, lo, hi)
            ticks = min(target_tick - tick, per_period - tick % per_period)
            run_main_loop(
                ticks, tick, eff_modes, eff_values, est_pos, est_vel, est_quat, pos, vel, quat, omega, motor_thrust,
                motor_cmd, allowed, control, integ, prev, desired, mel_memory, prev_modes, controller_type, param_values,
                gidx_pid, gidx_mel, k, specific_force, acc_sum, gyro_sum, last_motor_on, imu_bias[1], est_rpy_fw, gyro_dps,
                lo, hi,
            )
            clock[TICK] += ticks
            clock[SUMMED_TICKS] += ticks
            if clock[TICK] % per_period != 0:
                continue
            summed = clock[SUMMED_TICKS]
            dt = summed * dt_tick
            for i in range(lo, hi):
                for axis in range(3):
                    acc_sum[i, axis] /= summed
                    gyro_sum[i, axis] /= summed
            imu_sample(acc_sum, gyro_sum, dt, imu_bias, readings, imu_k, normal, cursor, lo, hi)
            acc_sum[lo:hi] = 0.0
            gyro_sum[lo:hi] = 0.0
            clock[SUMMED_TICKS] = 0
            for i in range(lo, hi):
                flying[i] = sup_state[i] == FLYING or sup_state[i] == WARNING_LEVEL_OUT
                for axis in range(3):
                    est_acc[i, axis] = readings[0, i, axis]
            predict_all(est_x, est_q, est_rotation, est_cov, readings[0], readings[1], flying, dt, est_noise, est_k, lo, hi)
            t_end = clock[TICK] * dt_tick
            out = _lps_out(t_end - dt, lps_outages)
            for i in range(n):
                mode = param_values[i, param_index[P_LOCO_MODE]]
                mode_ok = mode == LOCO_MODE_AUTO or mode == clock[ANCHOR_LOCO_MODE]
                listening[i] = not out and powered[i] and mode_ok
            count, total = measure_tags(t_end, pos, listening, lps_next_tx, lps_heard, lps_anchors, lps_wavevectors,
                                        lps_phases, lps_k, uniform, normal, cursor, tdoa_tags, tdoa_values, lo, hi)
            if total > 0:
                fuse_tdoa(est_x, est_cov, est_level, tdoa_tags, tdoa_values, count, lps_anchors[KNOWN_POSITIONS],
                          lps_k.firmware_std, est_k, scratch)
                lost = finalize_all(est_x, est_q, est_rotation, est_cov, est_k, lo, hi)
                if _any(lost, lo, hi):
                    reset_rows(lost, est_initial, est_x, est_q, est_rotation, est_cov, est_acc, est_level, est_initial,
                               est_initial_variance, est_k)
            for i in range(lo, hi):
                thrust_sum[i] += motor_thrust[i, 0] + motor_thrust[i, 1] + motor_thrust[i, 2] + motor_thrust[i, 3]
            clock[THRUST_SAMPLES] += 1
        if not serving:
            return
        done = job
        atomic_store(handoff, DONE, done)
