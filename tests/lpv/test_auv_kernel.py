"""Specification of the AUVs' compiled step (sim.auv_kernel): the design library's numpy cascade, to round-off, in every mode."""

import numpy as np
import pytest

from cfswarm.lpv.auv_tracking import AuvTrackingLoop
from cfswarm.sim_config import DroneLoss, FaultPlan, SimConfig
from cfswarm.swarm_state import References
from sim.agent_modes import FALLING, GROUND, HIGH_LEVEL, LANDING, SETPOINT
from sim.auv import AuvTransport
from sim.point_mass import LEVEL_OUT_S, SHUTDOWN_S

STARTS = np.array([[1.0, 1.0, 0.0], [3.0, 1.0, 0.0], [2.0, 2.5, 0.0], [0.5, 2.0, 0.0], [3.5, 2.8, 0.0]])
TICK_S = 0.02  # the ground station's 50 Hz
# The two differ by round-off (numpy interpolates over the whole grid through BLAS, the kernel over the cell's
# corners), which the closed loop's transients amplify. Measured over the flight below (seed 5), the station keeping
# and the thrust cap included: reported positions and velocities 1.6e-13 m, m/s; plant and controller states
# 2.8e-11, the station keeping's heading 3.6e-13 rad, inputs 3.7e-11 N, N m.
# The pitch's buoyancy couple 1 % too large moves the positions by 2.4 cm. (Over longer flights an AUV turning
# below its surge grid can amplify round-off to centimetres for a second: the numpy loop does so to a 1e-12 nudge.)
REPORTED_ROUND_OFF = 5e-11
LOOP_ROUND_OFF = 2e-9
POWER_LOSS = DroneLoss(agent=4, t=9.0, kind="power")


class NumpyAuvTransport(AuvTransport):
    """The transport as it was before its kernel: each sample the numpy cascade (AuvTrackingLoop.step) and the modes in numpy."""

    def _run(self, dt: float) -> None:
        for _ in range(max(1, int(round(dt / self.control_dt)))):
            self._physics_step(self.control_dt)

    def _physics_step(self, dt: float) -> None:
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
        self.position[:] = self.tracking.positions()
        self.position[touched_down, 2] = 0.0
        self.tracking.states[touched_down] = AuvTrackingLoop.states_at(self.position[touched_down], self.tracking.states[touched_down, 5])
        self.velocity[:] = np.where(planner[:, None], planned_vel[:, :3], self.tracking.velocities())
        self.mode[touched_down] = GROUND
        self.velocity[self.mode == GROUND] = 0.0
        self.t += dt


def helix(t: float) -> References:
    """Moving 3-D references round each start: a climbing circle of 0.6 m at 0.5 rad/s, 1 m up, with its velocity and acceleration."""
    phase = 0.5 * t + np.arange(STARTS.shape[0])
    offset = np.column_stack([0.6 * np.cos(phase), 0.6 * np.sin(phase), 1.0 + 0.05 * t * np.ones_like(phase)])
    velocity = np.column_stack([-0.3 * np.sin(phase), 0.3 * np.cos(phase), np.full_like(phase, 0.05)])
    acceleration = np.column_stack([-0.15 * np.cos(phase), -0.15 * np.sin(phase), np.zeros_like(phase)])
    return References(STARTS + offset, velocity, acceleration)


def fly(transport, observe) -> None:
    """Launch, stream the helix, starve agent 1 past level-out and agent 2 past shutdown, cut agent 4's power,
    stop agent 3, land the rest; observe(transport, what) after every tick."""
    transport.connect()
    transport.takeoff(1.0, 1.0)
    for _ in range(60):
        transport.advance(TICK_S)
        observe(transport, "launch")
    for tick in range(400):
        mask = np.ones(STARTS.shape[0], dtype=bool)
        mask[1] = not 150 <= tick < 200  # a second without setpoints: the level-out, then streaming again
        mask[2] = tick < 250  # never again: past the shutdown it falls
        transport.send(helix(transport.t), mask)
        if tick == 300:
            transport.emergency_stop(np.arange(STARTS.shape[0]) == 3)
        transport.advance(TICK_S)
        observe(transport, "stream")
    transport.land(1.0)
    for _ in range(80):
        transport.advance(TICK_S)
        observe(transport, "recovery")


def flight_record(transport) -> dict[str, list[np.ndarray]]:
    """Every tick's plant states, controller states, inputs, path and station-keeping headings, reported positions,
    velocities and modes."""
    record = {name: [] for name in ("states", "inner", "outer", "inputs", "heading", "hold", "position", "velocity", "mode")}

    def observe(swarm, _what):
        tracking = swarm.tracking
        for name, array in (("states", tracking.states), ("inner", tracking.inner_states), ("outer", tracking.outer_states),
                            ("inputs", tracking.inputs), ("heading", tracking.path_heading), ("hold", tracking.hold_heading),
                            ("position", swarm.position),
                            ("velocity", swarm.velocity), ("mode", swarm.mode)):
            record[name].append(array.copy())

    fly(transport, observe)
    return {name: np.array(arrays) for name, arrays in record.items()}


def open_swarm(kind, seed: int):
    return kind(SimConfig(agent_model="auv", seed=seed, faults=FaultPlan(drone_lost=(POWER_LOSS,))), STARTS, None, False)


@pytest.fixture(scope="module")
def flights():
    return flight_record(open_swarm(AuvTransport, 5)), flight_record(open_swarm(NumpyAuvTransport, 5))


def test_the_flight_passes_through_every_mode():
    seen = {}

    def observe(swarm, what):
        seen.setdefault(what, set()).update(int(mode) for mode in swarm.mode)

    fly(open_swarm(AuvTransport, 5), observe)
    assert seen["launch"] == {HIGH_LEVEL}
    assert seen["stream"] == {SETPOINT, GROUND}  # the fall, the power loss and the stop end on the floor at once
    assert {LANDING, GROUND} <= seen["recovery"]


def test_the_compiled_step_flies_every_mode_as_the_numpy_cascade_does(flights):
    compiled, reference = flights
    for name in ("position", "velocity"):
        np.testing.assert_allclose(compiled[name], reference[name], rtol=0, atol=REPORTED_ROUND_OFF, err_msg=name)
    for name in ("states", "inner", "outer", "inputs", "heading", "hold"):
        np.testing.assert_allclose(compiled[name], reference[name], rtol=0, atol=LOOP_ROUND_OFF, err_msg=name)
    assert np.array_equal(compiled["mode"], reference["mode"])


def test_the_flight_drove_the_cascade_hard(flights):
    compiled, _ = flights
    assert np.abs(compiled["inputs"][:, :, 0]).max() > 1.0  # N of thrust: the loop was driven, not at rest
    assert np.abs(compiled["states"][:, :, 4]).max() > 0.05  # rad of pitch: the jumps and the climb moved the attitude


def test_an_agent_starved_of_setpoints_lands_on_the_floor_where_it_fell(flights):
    compiled, _ = flights
    fall = 60 + 250 + int(SHUTDOWN_S / TICK_S)  # ticks: launch, streaming, then the watchdog's shutdown
    assert compiled["mode"][fall - 2, 2] == SETPOINT and compiled["position"][fall - 2, 2, 2] > 0.5
    assert np.all(compiled["mode"][fall:, 2] == GROUND)
    assert np.all(compiled["position"][fall:, 2] == compiled["position"][fall, 2]) and compiled["position"][fall, 2, 2] == 0.0


def test_the_same_seed_gives_the_same_compiled_flight_bit_for_bit(flights):
    again = flight_record(open_swarm(AuvTransport, 5))
    for name, array in flights[0].items():
        assert np.array_equal(array, again[name]), name


def test_a_tick_in_one_call_equals_its_samples_one_a_call():
    one_a_call = open_swarm(AuvTransport, 7)  # a drone to lose (at 9 s, after this flight): one sample a call
    batched = AuvTransport(SimConfig(agent_model="auv", seed=7), STARTS, None, False)
    for swarm in (one_a_call, batched):
        swarm.connect()
        swarm.takeoff(1.0, 1.0)
        swarm.advance(1.2)
        for _ in range(50):
            swarm.send(helix(swarm.t))
            swarm.advance(TICK_S)
    assert np.array_equal(batched.tracking.states, one_a_call.tracking.states)
    assert np.array_equal(batched.position, one_a_call.position)
