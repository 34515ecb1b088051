"""Specification of the unicycles' compiled step (sim.unicycle_kernel): the design library's tracking loop, to round-off."""

import numpy as np
import pytest

import sim
from cfswarm.lpv.controller_cache import load_controller
from cfswarm.lpv.unicycle_tracking import UnicycleTrackingLoop
from cfswarm.sim_config import SimConfig
from cfswarm.swarm_state import References

STARTS = np.array([[1.0, 1.0, 0.0], [3.0, 1.0, 0.0], [2.0, 2.5, 0.0], [0.5, 2.0, 0.0], [3.5, 2.8, 0.0]])
ROUND_OFF = 1e-10  # m, rad, m/s over a few hundred samples; a wrong term of the loop moves them by millimetres


def numpy_twin(transport) -> UnicycleTrackingLoop:
    """The library's numpy loop in the transport's current state: plant, controller and schedule."""
    tracking = transport.tracking
    twin = UnicycleTrackingLoop(load_controller(), tracking.constants, tracking.states, tracking.sample_time)
    twin.controller_states[:] = tracking.controller_states
    twin.schedule[:] = tracking.schedule
    return twin


def assert_same_unicycles(transport, twin: UnicycleTrackingLoop) -> None:
    np.testing.assert_allclose(transport.tracking.states, twin.states, rtol=0, atol=ROUND_OFF)
    np.testing.assert_allclose(transport.tracking.controller_states, twin.controller_states, rtol=0, atol=ROUND_OFF)
    np.testing.assert_allclose(transport.tracking.schedule, twin.schedule, rtol=0, atol=ROUND_OFF)
    np.testing.assert_allclose(transport.position[:, :2], twin.handle_positions(), rtol=0, atol=ROUND_OFF)
    np.testing.assert_allclose(transport.velocity[:, :2], twin.handle_velocities(), rtol=0, atol=ROUND_OFF)


@pytest.fixture
def transport():
    swarm = sim.open_sim_transport(SimConfig(agent_model="unicycle", seed=3), STARTS, None, realtime=False)
    swarm.connect()
    yield swarm
    swarm.close()


def test_under_the_planner_the_compiled_step_tracks_the_plan_as_the_library_loop_does(transport):
    transport.takeoff(0.5, 1.0)
    transport.advance(0.2)  # away from rest: the loop's states are not all zero
    twin = numpy_twin(transport)
    active = np.ones(STARTS.shape[0], dtype=bool)
    for _ in range(150):
        planned, velocity, acceleration, _ = transport.segments.evaluate(transport.t)
        twin.step(planned[:, :2], active, velocity[:, :2], acceleration[:, :2])
        transport.advance(twin.sample_time)
        assert_same_unicycles(transport, twin)
        np.testing.assert_allclose(transport.position[:, 2], planned[:, 2], rtol=0, atol=ROUND_OFF)


def test_streaming_the_compiled_step_follows_the_filter_segment_as_the_library_loop_does(transport):
    transport.takeoff(0.5, 1.0)
    transport.advance(1.5)
    rng = np.random.default_rng(0)
    twin = numpy_twin(transport)
    active = np.ones(STARTS.shape[0], dtype=bool)
    for k in range(300):
        goal = STARTS + [0.8, 0.3, 0.5] + 0.2 * np.sin(0.03 * k + np.arange(STARTS.shape[0]))[:, None]
        references = References(goal, rng.normal(0.0, 0.3, goal.shape), rng.normal(0.0, 0.5, goal.shape))
        transport.send(references)
        lead = -transport.stream_period[:, None]  # a fresh setpoint: q - T p, T the streaming period
        twin.step(goal[:, :2] + references.velocity[:, :2] * lead, active, references.velocity[:, :2],
                  references.acceleration[:, :2])
        transport.advance(twin.sample_time)
        assert_same_unicycles(transport, twin)
    assert np.abs(transport.tracking.inputs).max() > 0.1  # the loop was driven, not at rest
